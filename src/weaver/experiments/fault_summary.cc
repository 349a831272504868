#include "weaver/experiments/fault_summary.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace weaver::experiments {

namespace {

double OrMinusOne(double t) { return std::isfinite(t) ? t : -1.0; }

// Robot-clock times are sums of ticks: written to the microsecond.
double Micro(double t) { return std::round(t * 1e6) / 1e6; }

/// Copies the supervisor's fault log, a note when it overflowed, and the safe stop (if any).
void AddSupervisorLog(const stack::Supervisor& sup, RunSummary* summary) {
  for (int k = 0; k < sup.num_events(); ++k) {
    const stack::FaultEvent& e = sup.events()[static_cast<std::size_t>(k)];
    summary->fault_events.push_back(
        {stack::DetectionName(e.what), stack::ResponseName(e.response), Micro(e.t), e.where});
  }
  if (sup.events_dropped() > 0) {
    summary->approximations.push_back("fault_events: the log holds " +
                                      std::to_string(stack::kMaxFaultEvents) + " events; " +
                                      std::to_string(sup.events_dropped()) + " more were not kept");
  }
  if (sup.decision().safe_stop) {
    summary->safe_stop_reason = stack::DetectionName(sup.stop_reason());
    summary->safe_stop_s = Micro(sup.stop_time());
  }
}

/// Fills the detection and response of a started fault `f` of kind `kind` from the log: the
/// first detection of this kind while the fault was active (a timeout-based one may come up to
/// one tick after its end), then the first safe-stop or proprioceptive response, then a safe stop
/// inside that window.
void MatchDetection(const stack::Supervisor& sup, stack::FaultKind kind, InjectedFaultSummary& f) {
  const double until = f.ended_s >= 0.0 ? f.ended_s + 0.011 : 1e300;
  for (int k = 0; k < sup.num_events(); ++k) {
    const stack::FaultEvent& e = sup.events()[static_cast<std::size_t>(k)];
    if (e.t + 1e-6 < f.started_s || e.t > until || !stack::Detects(e.what, kind)) {
      continue;
    }
    if (!f.detected) {
      f.detected = true;
      f.detected_as = stack::DetectionName(e.what);
      f.reaction_s = std::max(0.0, Micro(e.t - f.started_s));
      f.response = stack::ResponseName(e.response);
      f.response_s = f.reaction_s;
    }
    if (e.response == stack::Response::kSafeStop ||
        e.response == stack::Response::kProprioceptive) {
      f.response = stack::ResponseName(e.response);
      f.response_s = std::max(0.0, Micro(e.t - f.started_s));
      break;
    }
  }
  if (sup.decision().safe_stop && sup.stop_time() + 1e-6 >= f.started_s &&
      sup.stop_time() <= until && f.detected) {
    f.response = "safe_stop";
    f.response_s = std::max(0.0, Micro(sup.stop_time() - f.started_s));
  }
}

/// One injected fault: what was injected, when it was active, and how it was handled;
/// `stale`: the controller's stale timeout [s].
InjectedFaultSummary SummariseInjection(const stack::Supervisor& sup, const stack::Injection& inj,
                                        const std::string& segment, double stale) {
  InjectedFaultSummary f;
  f.kind = stack::FaultKindName(inj.spec.kind);
  f.segment = segment;
  f.target = inj.spec.target;
  f.magnitude = inj.spec.magnitude;
  f.duration_s = OrMinusOne(inj.spec.duration_s < 1e299 ? inj.spec.duration_s : NAN);
  f.mandates_stop = stack::MandatesStop(inj.spec.kind, inj.spec.duration_s, stale);
  const bool started = inj.started_s != stack::kNeverSampled;
  f.started_s = started ? Micro(inj.started_s) : -1.0;
  f.ended_s = inj.ended_s != stack::kNeverSampled ? Micro(inj.ended_s) : -1.0;
  f.response = "none";
  if (started) MatchDetection(sup, inj.spec.kind, f);
  return f;
}

}  // namespace

void AddFaultSummary(const stack::Controller& controller,
                     const std::vector<stack::Injection>* injections,
                     const std::vector<std::string>& segments, RunSummary* summary) {
  const stack::Supervisor& sup = controller.supervisor();
  AddSupervisorLog(sup, summary);
  if (injections == nullptr) return;
  const double stale = controller.config().controller.stale_timeout;
  for (std::size_t i = 0; i < injections->size(); ++i) {
    summary->injected_faults.push_back(
        SummariseInjection(sup, (*injections)[i], i < segments.size() ? segments[i] : "", stale));
  }
}

}  // namespace weaver::experiments
