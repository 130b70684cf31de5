// shc — the command-line front end. The only place that reads argv or prints for humans.

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "engine/cli/cli_common.h"
#include "engine/common/version.h"

int main(int argc, char** argv) {
  using namespace shc::cli;
  UseOneBlasThread();
  CLI::App app{"shc: Monte Carlo fault-campaign engine for self-healing control of single-rotor "
               "unmanned helicopters"};
  app.set_version_flag("--version", std::string("shc ") + shc::kEngineVersion + " (git " +
                                        shc::kGitRevision + ")\nblas: " + BlasLibraryDescription());
  RegisterModelCommands(app);
  RegisterReportCommands(app);
  RegisterCampaignStoreCommands(app);
  RegisterCampaignCheckCommand(app);
  RegisterCampaignRunCommand(app);
  RegisterFlyCommand(app);
  RegisterReplayCommand(app);
  RegisterSearchCommands(app);
  RegisterSynthCommands(app);
  RegisterFddCommands(app);

  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      throw InputError("shc", "a subcommand is required (see shc --help)");
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the parse error
    return code == 0 ? kExitOk : kExitBadInput;
  } catch (const InputError& e) {
    std::fputs(e.what(), stderr);
    return kExitBadInput;
  } catch (const GateFailure& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitGateFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shc: internal error: %s\n", e.what());
    return kExitInternal;
  }
  return kExitOk;
}
