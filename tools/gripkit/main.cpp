// gripkit: the command line. Sub-commands live in cmd_*.cpp and register themselves.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "tools/gripkit/command.hpp"
#include "tools/gripkit/config_dir_option.hpp"

namespace gk::tools {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

int& exit_code() {
  static int code = 0;
  return code;
}

}  // namespace gk::tools

namespace {

// Lets every sub-command take the root's options (gripkit run --config-dir DIR ...).
void fall_through(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    sub->fallthrough();
    fall_through(*sub);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gripkit: grasping on CAN-connected robots (HAL, firmware, simulator, planners)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gripkit 0.1.0");
  auto& registry = gk::tools::command_registry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  gk::tools::add_config_dir_option(app);
  for (const auto& entry : registry) entry.add(app);
  fall_through(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "gripkit: %s (see --help)\n", e.what());
    return 2;
  } catch (const gk::tools::UsageError& e) {
    std::fprintf(stderr, "gripkit: %s\n", e.what());
    return 2;
  } catch (const gk::tools::Failure& e) {
    std::fprintf(stderr, "gripkit: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gripkit: error: %s\n", e.what());
    return 1;
  }
  return gk::tools::exit_code();
}
