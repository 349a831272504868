#!/usr/bin/env python3
"""scripts/make-results-doc: sections carried over from the previous file (--carry) and its
errors, on a small hand-made results file. Standard library only; run by ctest (label unit)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "make-results-doc")

PREVIOUS = """# Results: simulation vs paper

## 4c. Foot orientation on slopes (issue 12, sec 3.2)

Command: `weaver experiment --scenario slopes ...`.

| segment | aligned CoT |
|---|---|
| up10 | 18.01 ± 0.26 |

## 4d. Faults: detection and response (issue 14)

Not run.

## 7. Calibration of (20)–(22)

| course | r_e | h_e | r_p | chosen set | CoT |
|---|---|---|---|---|---|
| flat | 0.014 | 0.007 | 0.680 | 10000 / 1.1 / 0.0600 | 9.54 ± 0.02 |
| slope | 0.203 | 0.066 | 0.637 | 1060 / 0.6 / 0.0989 | 16.71 ± 0.04 |

## 8. Differences from the paper and why

<!-- differences:begin -->
- hand-written
<!-- differences:end -->
"""


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


class ResultsDocTest(unittest.TestCase):
    """A scratch directory holding the previous results file (PREVIOUS) as results.md."""

    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.out = os.path.join(self.dir.name, "results.md")
        with open(self.out, "w", encoding="utf-8") as fh:
            fh.write(PREVIOUS)

    def tearDown(self):
        self.dir.cleanup()

    def read(self):
        with open(self.out, encoding="utf-8") as fh:
            return fh.read()

    def write_json(self, path, value):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(value, fh)

    def regenerate(self, *args):
        """Runs the script into results.md; fails the test unless it succeeds; the new text."""
        r = run(*args, "--out", self.out)
        self.assertEqual(r.returncode, 0, r.stderr)
        return self.read()


class CarryTest(ResultsDocTest):

    def section(self, text, head):
        i = text.index(head)
        j = text.find("\n## ", i + 1)
        return text[i:j if j >= 0 else len(text)]

    def test_carried_section_is_kept_and_marked_once(self):
        for _ in range(2):  # a second regeneration must not mark it twice
            r = run("--carry", "slopes", "--out", self.out)
            self.assertEqual(r.returncode, 0, r.stderr)
        text = self.read()
        slopes = self.section(text, "## 4c.")
        self.assertIn("| up10 | 18.01 ± 0.26 |", slopes)
        self.assertEqual(slopes.count("Carried over unchanged"), 1)
        self.assertIn("--carry slopes", text.split("## 4c.")[0])  # in the regenerate command
        self.assertIn("- hand-written", text)
        # Faults were not carried: regenerated from nothing, so "not run", and not marked.
        self.assertNotIn("Carried over", self.section(text, "## 4d."))

    def test_carried_calibration_still_gives_the_flat_stride_target(self):
        r = run("--carry", "calibration", "--out", self.out)
        self.assertEqual(r.returncode, 0, r.stderr)
        text = self.read()
        self.assertIn("| fitted f_stride ≥ 1.0 Hz on flat ground | 1.1 Hz (calib_flat, from the "
                      "carried section 7) | met |", text)
        self.assertIn("| flat | 0.014 | 0.007 | 0.680 | 10000 / 1.1 / 0.0600 |",
                      self.section(text, "## 7."))

    def test_carry_of_a_missing_section_is_an_error_naming_it(self):
        r = run("--carry", "terrain", "--out", self.out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("## 6.", r.stderr)
        self.assertEqual(self.read(), PREVIOUS)  # nothing overwritten

    def test_carry_and_input_together_is_an_error(self):
        r = run("--carry", "slopes", "--slopes", self.dir.name, "--out", self.out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--carry slopes", r.stderr)

    def test_unknown_section_is_an_error(self):
        r = run("--carry", "grass", "--out", self.out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("grass", r.stderr)


class OdometrySectionTest(ResultsDocTest):
    """Section 2b from a hand-made grass campaign: drift per set beside OKVIS's, and the target."""

    def setUp(self):
        super().setUp()
        root = os.path.join(self.dir.name, "grass")
        drift = {"combined": [1.0, 1.5, 4.5], "exteroceptive": [0.5, 1.0, 1.5]}
        for mode, values in drift.items():
            for seed, d in enumerate(values, start=1):
                self.write_json(os.path.join(root, "runs", f"{mode}-seed{seed}", "summary.json"),
                                {"mode": mode, "seed": seed, "odometry": {
                                    "source": "vio", "evaluated": True, "drift_pct": d,
                                    "front_end": {"frames": 100, "blind_frames": 25}}})
        sets = {m: {"finished": 3, "attempted": 3, "odometry": {
            "source": "vio", "evaluated": True,
            "drift_pct": {"mean": sum(v) / 3, "std": 0.5, "max": max(v)},
            "ate_m": {"mean": 0.1, "std": 0.01}, "rpe_per_m": {"mean": 0.05},
            "yaw_drift_abs_deg": {"mean": 0.4, "std": 0.1}}} for m, v in drift.items()}
        self.write_json(os.path.join(root, "experiment.json"),
                        {"scenario": "grass", "baseline": "exteroceptive", "sets": sets})
        self.root = root

    def test_drift_per_set_and_whether_the_target_is_met(self):
        text = self.regenerate("--grass", self.root)
        self.assertIn("OKVIS drifts 4 ± 1.9 %", text)
        # Mean 2.33 % and one run above 4 %: missed twice over; 1.00 % and none above: met.
        self.assertIn("| grass | combined | vio | 2.33 ± 0.50 | 4.50 | 1 of 3 | 0.100 ± 0.010 | "
                      "0.050 | 0.40 ± 0.10 | 25 % | **not met** |", text)
        self.assertIn("| grass | exteroceptive | vio | 1.00 ± 0.50 | 1.50 | 0 of 3 |", text)
        self.assertIn("| 25 % | met |", text)


class HeldOutOrderTest(ResultsDocTest):
    """The CoT ordering target from a hand-made testbed campaign: the row shows the order the
    sets came out in, not the one the paper wants."""

    def test_the_row_shows_the_measured_order(self):
        root = os.path.join(self.dir.name, "testbed")
        os.makedirs(os.path.join(root, "runs"))
        cot = {"exteroceptive": (14.22, 0.27), "proprioceptive": (13.83, 0.16),
               "non-adaptive": (35.12, 7.88)}
        sets = {m: {"finished": 3, "attempted": 3, "cot_mean": c, "cot_se": se}
                for m, (c, se) in cot.items()}
        self.write_json(os.path.join(root, "experiment.json"),
                        {"scenario": "testbed", "baseline": "non-adaptive", "sets": sets})
        text = self.regenerate("--testbed", root)
        self.assertIn("| exteroceptive 14.22 ± 0.27 (SE) > proprioceptive 13.83 ± 0.16 (SE) < "
                      "non-adaptive 35.12 ± 7.88 (SE) | **not met** |", text)


if __name__ == "__main__":
    unittest.main()
