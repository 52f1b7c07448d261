// `rangesift`: the command-line tool. Each verb lives in its own <verb>_command.cpp and registers itself
// through commands.hpp; this file only builds the parser and dispatches.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "tools/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rangesift: range-enhanced SIFT object recognition tools", "rangesift"};
  app.require_subcommand(1);
  app.set_version_flag("--version", RANGESIFT_VERSION);
  int exit_code = 0;
  rangesift::tools::register_all(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rangesift: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
