// `rotorsweep trim` and `rotorsweep linearize`: the hover trim and the bare-airframe state-space
// model of a scenario's vehicle.
#include <fmt/core.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "campaigns/print_stderr.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "core/config/error.h"
#include "core/math/constants.h"
#include "core/scenario/build.h"
#include "core/sim/linearize.h"
#include "core/sim/simulator.h"

namespace rotorsweep::cli {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

const char* ChannelName(sim::ChannelKind k) {
  switch (k) {
    case sim::ChannelKind::kCollective: return "collective";
    case sim::ChannelKind::kCyclicCos: return "cyclic_cos";
    case sim::ChannelKind::kCyclicSin: return "cyclic_sin";
    case sim::ChannelKind::kSpeed: return "speed";
  }
  return "?";
}

// Loads the scenario and builds the simulator; prints errors and returns nullptr on bad input.
std::unique_ptr<sim::Simulator> Load(const AnalysisOptions& o, scenario::LoadedScenario& loaded,
                                     const char* command) {
  try {
    loaded = scenario::LoadScenario(o.files, o.sets);
    return std::make_unique<sim::Simulator>(loaded.model);
  } catch (const config::ConfigErrors& e) {
    for (const auto& error : e.errors()) campaigns::PrintStderr("{}\n", error.ToString());
  } catch (const std::exception& e) {
    campaigns::PrintStderr("rotorsweep {}: {}\n", command, e.what());
  }
  return nullptr;
}

}  // namespace

int Trim(const AnalysisOptions& o) {
  scenario::LoadedScenario loaded;
  auto s = Load(o, loaded, "trim");
  if (!s) return kExitBadInput;
  const sim::TrimResult& t = s->trim();
  const auto& m = s->model();
  fmt::print("{}\n", t.message);
  fmt::print("target       thrust {:.4f} N (m g), moments 0\n", m.total_mass * m.gravity.g);
  fmt::print("achieved     thrust {:.4f} N, moments ({:+.2e}, {:+.2e}, {:+.2e}) N m\n", t.u[0], t.u[1],
             t.u[2], t.u[3]);
  fmt::print("channels\n");
  for (std::size_t k = 0; k < t.channels.size(); ++k) {
    const auto& ch = t.channels[k];
    const bool angle = ch.kind != sim::ChannelKind::kSpeed;
    fmt::print("  {:<10} {:<11} {:>10.4f} {}\n", m.rotors[ch.rotor].name, ChannelName(ch.kind),
               angle ? t.c[k] * kRadToDeg : t.c[k] * 60 / (2 * rotorsweep::math::kPi), angle ? "deg" : "rpm");
  }
  fmt::print("rotors (quasi-steady hover, out of ground effect)\n");
  for (std::size_t i = 0; i < m.rotors.size(); ++i) {
    const std::string inner =
        m.rotors[i].two_region_inflow()
            ? fmt::format(" (outside the wake; inside {:.4f} over {:.0f} % of the disk)", t.point.lambda0_inner[i],
                          100 * m.rotors[i].wake_area_fraction)
            : "";
    fmt::print("  {:<10} thrust {:.4f} N  torque {:.4f} N m  shaft power {:.1f} W  lambda0 {:.4f}{}\n",
               m.rotors[i].name, t.point.thrust[i], t.point.torque[i], t.point.power[i], t.point.lambda0[i],
               inner);
  }
  fmt::print("control effectiveness B = d[T, Mx, My, Mz]/dc (rows), channels in the order above\n");
  for (int r = 0; r < 4; ++r) {
    std::string row;
    for (int c = 0; c < t.B.cols(); ++c) row += fmt::format(" {:+10.4g}", t.B(r, c));
    fmt::print(" {}\n", row);
  }
  return t.converged ? kExitOk : kExitRunsFailed;
}

int Linearize(const AnalysisOptions& o) {
  scenario::LoadedScenario loaded;
  auto s = Load(o, loaded, "linearize");
  if (!s) return kExitBadInput;
  sim::LinearModel lm;
  try {
    lm = sim::LinearizeHover(*s, o.height);
  } catch (const std::exception& e) {
    campaigns::PrintStderr("rotorsweep linearize: {}\n", e.what());
    return kExitBadInput;
  }
  fmt::print("{}\n", lm.message);
  fmt::print("{} states, {} inputs\n", lm.A.rows(), lm.B.cols());
  fmt::print("eigenvalues of A (1/s), sorted by real part:\n");
  for (int k = 0; k < lm.eigenvalues.size(); ++k) {
    const auto ev = lm.eigenvalues[k];
    if (std::abs(ev.imag()) > 1e-9) {
      fmt::print("  {:+12.5f} {:+12.5f}i   (ω_n {:.4f} rad/s, ζ {:+.3f})\n", ev.real(), ev.imag(),
                 std::abs(ev), -ev.real() / std::abs(ev));
    } else {
      fmt::print("  {:+12.5f}\n", ev.real());
    }
  }
  if (!o.out.empty()) {
    nlohmann::json j;
    j["message"] = lm.message;
    j["residual"] = lm.residual;
    j["states"] = lm.states;
    j["inputs"] = lm.inputs;
    auto matrix = [](const Eigen::MatrixXd& M) {
      nlohmann::json rows = nlohmann::json::array();
      for (int r = 0; r < M.rows(); ++r) {
        nlohmann::json row = nlohmann::json::array();
        for (int c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
        rows.push_back(row);
      }
      return rows;
    };
    j["A"] = matrix(lm.A);
    j["B"] = matrix(lm.B);
    j["x0"] = std::vector<double>(lm.x0.data(), lm.x0.data() + lm.x0.size());
    j["u0"] = std::vector<double>(lm.u0.data(), lm.u0.data() + lm.u0.size());
    nlohmann::json ev = nlohmann::json::array();
    for (int k = 0; k < lm.eigenvalues.size(); ++k) ev.push_back({lm.eigenvalues[k].real(), lm.eigenvalues[k].imag()});
    j["eigenvalues"] = ev;
    std::ofstream f(o.out);
    if (!(f << j.dump(1) << "\n")) {
      campaigns::PrintStderr("rotorsweep linearize: cannot write {}\n", o.out);
      return kExitBadInput;
    }
    fmt::print("state-space model written to {}\n", o.out);
  }
  return kExitOk;
}

}  // namespace rotorsweep::cli
