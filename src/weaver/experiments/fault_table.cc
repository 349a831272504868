#include "weaver/experiments/fault_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "weaver/experiments/report.h"
#include "weaver/experiments/text_file.h"

namespace weaver::experiments {

namespace {

using json = nlohmann::json;

std::string Fmt(const char* f, double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), f, x);
  return buf;
}

/// What the runs of one fault case add up to.
struct CaseTally {
  int runs = 0, injected = 0, detected = 0, up = 0, finished = 0, stopped = 0, crashes = 0,
      lost = 0;
  /// Whether any injected fault of the case mandates a safe stop.
  bool stop_expected = false;
  std::set<std::string> kinds;
  /// How often each response was taken, over every started fault.
  std::map<std::string, int> responses;
  /// Detection and response delays [s] of the detected faults.
  std::vector<double> reactions;
  std::vector<double> responded;
  json run_list = json::array();
};

/// Adds one run's injected faults to the tally; returns whether all of them started and whether
/// all the started ones were detected (both false where the run injected none).
std::pair<bool, bool> TallyInjectedFaults(const RunSummary& s, CaseTally& t) {
  bool all_started = !s.injected_faults.empty();
  bool all_detected = !s.injected_faults.empty();
  for (const InjectedFaultSummary& f : s.injected_faults) {
    t.kinds.insert(f.kind);
    t.stop_expected |= f.mandates_stop;
    if (f.started_s < 0.0) {
      all_started = false;
      continue;
    }
    if (!f.detected) all_detected = false;
    if (f.detected) {
      t.reactions.push_back(f.reaction_s);
      t.responded.push_back(f.response_s);
    }
    ++t.responses[f.response];
  }
  return {all_started, all_detected};
}

/// Adds one run of a case to the tally, and its line to the case's run list.
void TallyRun(const CampaignEntry& e, EntryState state, const RunRecord& r, CaseTally& t) {
  ++t.runs;
  if (state == EntryState::kFailed) ++t.crashes;
  if (!r.summary) {
    ++t.lost;
    t.run_list.push_back({{"id", e.id}, {"outcome", nullptr}, {"error", r.error}});
    return;
  }
  const RunSummary& s = *r.summary;
  const auto [all_started, all_detected] = TallyInjectedFaults(s, t);
  t.injected += all_started ? 1 : 0;
  t.detected += all_started && all_detected ? 1 : 0;
  t.up += s.outcome != RunOutcome::kFell && s.outcome != RunOutcome::kFailed ? 1 : 0;
  t.finished += s.finished() ? 1 : 0;
  t.stopped += s.outcome == RunOutcome::kStopped ? 1 : 0;
  t.run_list.push_back({{"id", e.id},
                        {"outcome", OutcomeName(s.outcome)},
                        {"message", s.message},
                        {"distance_m", s.distance_m},
                        {"injected_faults", json::parse(InjectedFaultsJson(s.injected_faults))}});
}

/// The response taken most often ("none" where none was); ties go to the first by name.
std::string CommonestResponse(const std::map<std::string, int>& responses) {
  std::string response = "none";
  int best = 0;
  for (const auto& [name, n] : responses) {
    if (n > best) {
      best = n;
      response = name;
    }
  }
  return response;
}

/// Mean and maximum of `xs` (0 and 0 where empty).
std::pair<double, double> MeanMax(const std::vector<double>& xs) {
  double mean = 0.0;
  double max = 0.0;
  for (double x : xs) {
    mean += x / static_cast<double>(xs.size());
    max = std::max(max, x);
  }
  return std::pair{mean, max};
}

/// One case's line of faults.json.
json CaseJson(const std::string& set, const CaseTally& t) {
  const auto [mean, max] = MeanMax(t.reactions);
  const auto [r_mean, r_max] = MeanMax(t.responded);
  const bool ok = t.crashes == 0 && t.lost == 0 && t.injected == t.runs &&
                  t.detected == t.injected && t.up == t.runs &&
                  (t.stop_expected ? t.stopped == t.runs : true);
  std::string kind_list;
  for (const auto& k : t.kinds) kind_list += (kind_list.empty() ? "" : "+") + k;
  return {{"case", set},
          {"kinds", kind_list},
          {"runs", t.runs},
          {"injected", t.injected},
          {"detected", t.detected},
          {"stayed_up", t.up},
          {"finished", t.finished},
          {"stopped_safely", t.stopped},
          {"stop_mandated", t.stop_expected},
          {"crashes", t.crashes},
          {"lost", t.lost},
          {"reaction_s_mean", t.reactions.empty() ? json(nullptr) : json(mean)},
          {"reaction_s_max", t.reactions.empty() ? json(nullptr) : json(max)},
          {"response_s_mean", t.responded.empty() ? json(nullptr) : json(r_mean)},
          {"response_s_max", t.responded.empty() ? json(nullptr) : json(r_max)},
          {"response", CommonestResponse(t.responses)},
          {"as_expected", ok},
          {"runs_detail", t.run_list}};
}

}  // namespace

std::string AggregateFaults(const Campaign& campaign, const std::vector<RunRecord>& records,
                            const std::vector<EntryState>& states) {
  json cases = json::array();
  for (const std::string& set : campaign.sets) {
    CaseTally tally;
    for (std::size_t i = 0; i < campaign.entries.size(); ++i) {
      if (campaign.entries[i].set != set) continue;
      TallyRun(campaign.entries[i], states[i], records[i], tally);
    }
    cases.push_back(CaseJson(set, tally));
  }
  json j = {
      {"scenario", campaign.scenario}, {"runs_per_case", campaign.runs_per_set}, {"cases", cases}};
  return j.dump(2) + "\n";
}

std::string FaultTableMarkdown(const std::string& faults_json) {
  const json j = json::parse(faults_json);
  std::string t =
      "| case | injected | detected | stayed up | finished | stopped safely | crashes | lost | "
      "detected after [s] mean / max | response | responded after [s] mean / max | "
      "as expected |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : j.at("cases")) {
    const int runs = c.at("runs").get<int>();
    auto frac = [&](const char* key) {
      return std::to_string(c.at(key).get<int>()) + "/" + std::to_string(runs);
    };
    const auto pair = [&](const char* mean, const char* max) {
      return c.at(mean).is_null() ? std::string("-")
                                  : Fmt("%.2f", c.at(mean).get<double>()) + " / " +
                                        Fmt("%.2f", c.at(max).get<double>());
    };
    t += "| " + c.at("case").get<std::string>() +
         (c.at("stop_mandated").get<bool>() ? " (stop)" : "") + " | " + frac("injected") + " | " +
         frac("detected") + " | " + frac("stayed_up") + " | " + frac("finished") + " | " +
         frac("stopped_safely") + " | " + std::to_string(c.at("crashes").get<int>()) + " | " +
         std::to_string(c.at("lost").get<int>()) + " | " +
         pair("reaction_s_mean", "reaction_s_max") + " | " + c.at("response").get<std::string>() +
         " | " + pair("response_s_mean", "response_s_max") + " | " +
         (c.at("as_expected").get<bool>() ? "yes" : "**no**") + " |\n";
  }
  return t;
}

void WriteFaultReport(const std::filesystem::path& dir, const Campaign& campaign,
                      const std::vector<RunRecord>& records, const std::vector<EntryState>& states,
                      const std::string& note) {
  const std::string text = AggregateFaults(campaign, records, states);
  const std::string table = FaultTableMarkdown(text);
  WriteAtomically(dir / "faults.json", text);
  WriteAtomically(dir / "faults.md",
                  "Fault campaign on " + campaign.scenario + ", " +
                      std::to_string(campaign.runs_per_set) +
                      " runs per case (simulation; faults injected at the robot interface). "
                      "\"(stop)\": the fault mandates a safe stop.\n\n" +
                      table + (note.empty() ? "" : "\n" + note + "\n"));
  std::string html =
      "<!doctype html><meta charset=utf-8><title>Fault campaign</title>"
      "<style>body{font-family:sans-serif}td,th{border:1px solid #ccc;padding:2px 6px}"
      "table{border-collapse:collapse}</style><h1>Fault campaign: " +
      HtmlEscape(campaign.scenario) +
      "</h1><p>Simulation (MuJoCo), faults injected at the robot "
      "interface; " +
      std::to_string(campaign.runs_per_set) + " runs per case.</p><table>";
  const json j = json::parse(text);
  html +=
      "<tr><th>case<th>kinds<th>injected<th>detected<th>stayed up<th>finished<th>stopped "
      "safely<th>crashes<th>lost<th>detected after, mean [s]<th>response<th>responded "
      "after, mean [s]<th>as expected</tr>";
  for (const auto& c : j.at("cases")) {
    html += "<tr><td>" + HtmlEscape(c.at("case").get<std::string>()) + "<td>" +
            HtmlEscape(c.at("kinds").get<std::string>());
    for (const char* k :
         {"injected", "detected", "stayed_up", "finished", "stopped_safely", "crashes", "lost"}) {
      html += "<td>" + std::to_string(c.at(k).get<int>());
    }
    html +=
        "<td>" +
        (c.at("reaction_s_mean").is_null() ? std::string("-")
                                           : Fmt("%.3f", c.at("reaction_s_mean").get<double>())) +
        "<td>" + HtmlEscape(c.at("response").get<std::string>()) + "<td>" +
        (c.at("response_s_mean").is_null() ? std::string("-")
                                           : Fmt("%.3f", c.at("response_s_mean").get<double>())) +
        "<td>" + (c.at("as_expected").get<bool>() ? "yes" : "<b>no</b>") + "</tr>";
  }
  html += "</table>" + (note.empty() ? "" : "<p>" + HtmlEscape(note) + "</p>") + "\n";
  WriteAtomically(dir / "report.html", html);
  std::printf("%s", table.c_str());
}

}  // namespace weaver::experiments
