// tangible: touch the reconstructed mesh behind real photos. `tangible VERB --help` for each verb.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli_common.h"

int main(int argc, char** argv) {
  using namespace tangible::cli;
  CLI::App app{"tangible: makes photographs of real scenes touchable with a haptic device"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tangible 0.1.0");
  app.option_defaults()->always_capture_default();  // every --help shows each option's default
  app.footer("Example: tangible make-sample sample && tangible view sample\n`tangible VERB --help` for each verb.");
  int exit_code = kExitOk;
  register_info(app, exit_code);
  register_prep(app, exit_code);
  register_make_mesh(app, exit_code);
  register_project(app, exit_code);
  register_check_alignment(app, exit_code);
  register_replay(app, exit_code);
  register_run(app, exit_code);
  register_render(app, exit_code);
  register_view(app, exit_code);
  register_make_sample(app, exit_code);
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
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "tangible: out of memory\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "tangible: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return exit_code;
}
