// sphmap: the command line. Each subcommand lives in its own cmd_*.cpp and registers itself.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>

#include "command.h"
#include "sphmap/io_signal.h"

namespace {

extern "C" void onSignal(int sig) {
    sphmap::removeTemporaryFiles();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

const char* kFooter = R"(Examples:
  sphmap convert probe.exr -o probe_latlong.exr --to latlong
  sphmap convert env.hdr -o env_sphere.exr --to sphere --size 1024 --filter area --rotate 90,0,0
  sphmap compare a.exr b.exr --json
  sphmap info env.exr
  sphmap CMD --help        (options and examples of one command)

)"
    "Exit codes: 0 success, 1 runtime failure (unreadable input, failed write), 2 usage error\n"
    "(unknown option, bad value).";

const char* kExitCodes =
    "Exit codes: 0 success, 1 runtime failure (unreadable input, failed write), 2 usage error\n"
    "(unknown option, bad value).";

} // namespace

int main(int argc, char** argv) {
    using namespace sphmap::cli;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);

    CLI::App app{"sphmap: sphere maps and other environment maps: crop mirror-ball photos, convert layouts,\n"
                 "blur on the sphere (prefiltered chains as mip-mapped EXR or KTX2), spherical harmonics, the DFG\n"
                 "table, compare and inspect.",
                 "sphmap"};
    app.footer(kFooter);
    app.require_subcommand(1, 1);
    app.set_version_flag("--version", "sphmap 0.1.0");
    auto& g = globals();
    app.add_flag("-q,--quiet", g.quiet, "No progress bars or notes (warnings and errors still print)");
    app.add_option("--threads", g.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 1024))->capture_default_str();

    std::vector<Command> cmds = commands();
    std::sort(cmds.begin(), cmds.end(), [](const Command& a, const Command& b) {
        return a.order != b.order ? a.order < b.order : a.name < b.name;
    });
    std::map<std::string, std::function<int()>> runners;
    for (const auto& c : cmds) {
        CLI::App* sub = app.add_subcommand(c.name, c.summary);
        // Global options are accepted after the subcommand name too.
        sub->add_flag("-q,--quiet", g.quiet, "No progress bars or notes");
        sub->add_option("--threads", g.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 1024));
        runners[c.name] = c.setup(*sub);
        // Every command's help ends with the exit codes, as the main help does.
        sub->footer(sub->get_footer() + (sub->get_footer().empty() ? "" : "\n\n") + kExitCodes);
    }

    std::string cmdName = "sphmap";
    if (argc > 1 && argv[1][0] != '-' && std::none_of(cmds.begin(), cmds.end(), [&](const Command& c) { return c.name == argv[1]; })) {
        std::string names;
        for (const auto& c : cmds) names += (names.empty() ? "" : ", ") + c.name;
        std::cerr << "sphmap: error: unknown command '" << argv[1] << "' (allowed: " << names << ")\n"
                  << "Run 'sphmap --help' for the commands and examples.\n";
        return kExitUsage;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string where = "sphmap";
        for (auto* sub : app.get_subcommands()) where += " " + sub->get_name();
        std::cerr << where << ": error: " << e.what() << "\n";
        std::cerr << "Run '" << where << " --help' for the options and examples.\n";
        return kExitUsage;
    }
    for (auto* sub : app.get_subcommands()) cmdName = sub->get_name();
    try {
        return runners.at(cmdName)();
    } catch (const UsageError& e) {
        std::cerr << "sphmap " << cmdName << ": error: " << e.what() << "\n";
        return kExitUsage;
    } catch (const RuntimeError& e) {
        std::cerr << "sphmap " << cmdName << ": error: " << e.what() << "\n";
        return kExitFailure;
    } catch (const std::bad_alloc&) {
        std::cerr << "sphmap " << cmdName << ": error: out of memory\n";
        return kExitFailure;
    } catch (const std::exception& e) {
        std::cerr << "sphmap " << cmdName << ": error: " << e.what() << "\n";
        return kExitFailure;
    }
}
