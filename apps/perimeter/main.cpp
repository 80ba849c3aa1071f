// SPDX-License-Identifier: MIT
// The `perimeter` command line. Subcommands live in cmd_*.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"

namespace perimeter::cli {

std::vector<Registered>& registry() {
  static std::vector<Registered> r;
  return r;
}

bool register_command(const char* name, AddCommand add) {
  registry().push_back({name, add});
  return true;
}

io::Scenario load_scenario(const std::string& path) {
  if (path.empty()) return io::parse_scenario(io::default_scenario_yaml(), "<default scenario>");
  return io::load_scenario_file(path);
}

void print_warnings(const io::Scenario& sc) {
  for (const auto& w : sc.warnings) std::fprintf(stderr, "warning: %s: %s\n", sc.source.c_str(), w.c_str());
  for (const auto& n : sc.notes) std::fprintf(stderr, "note: %s: %s\n", sc.source.c_str(), n.c_str());
}

CLI::Validator number_validator(bool non_negative) {
  return CLI::Validator(
      [non_negative](std::string& text) -> std::string {
        double v = 0.0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        const bool ok = used == text.size() && !text.empty() && std::isfinite(v) && (non_negative ? v >= 0.0 : v > 0.0);
        if (ok) return "";
        return std::string("expected a number ") + (non_negative ? ">= 0" : "> 0") + ", got '" + text + "'";
      },
      non_negative ? "NONNEGATIVE" : "POSITIVE");
}

}  // namespace perimeter::cli

int main(int argc, char** argv) {
  using namespace perimeter;
  CLI::App app{
      "perimeter: a team of aerial robots converges to and circulates along a closed 3D curve,\n"
      "with decentralized collision avoidance (Pimenta et al., Advanced Robotics 2013).\n\n"
      "  perimeter run                          the built-in scenario: the paper's curve, six robots\n"
      "  perimeter run scenarios/fig6_4.yaml    a scenario file (see README: 'Writing a scenario')\n"
      "  perimeter control --scenario S --positions P.csv   one control step, as CSV\n"
      "  perimeter <command> --help             each command's options\n\n"
      "Exit status: 0 success, 2 bad input (the message names the file, line and field)."};
  app.name("perimeter");
  app.set_version_flag("--version", std::string("perimeter ") + PERIMETER_VERSION);
  app.require_subcommand(1);
  auto& reg = cli::registry();
  std::sort(reg.begin(), reg.end(), [](const auto& a, const auto& b) { return std::string(a.name) < b.name; });
  cli::Action action;
  for (const auto& r : reg) r.add(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "\ninternal error: %s\n", e.what());
    return 1;
  }
}
