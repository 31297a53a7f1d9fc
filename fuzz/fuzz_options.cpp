// libFuzzer target: the option parser. The bytes are split at NUL or newline into an argument
// list that every registered subcommand's CLI11 setup parses (the command is not run), and the
// value parsers (sizes, triples, layouts, filters) are fed the same strings.
#include <cstdint>
#include <string>
#include <vector>

#include "command.h"

using namespace sphmap::cli;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> args;
    std::string cur;
    for (size_t i = 0; i < size; ++i) {
        const char c = char(data[i]);
        if (c == '\0' || c == '\n') {
            args.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    args.push_back(cur);
    if (args.size() > 32) args.resize(32);
    for (const auto& a : args) {
        for (sphmap::Layout l : {sphmap::Layout::Sphere, sphmap::Layout::LatLong, sphmap::Layout::CubeStrip, sphmap::Layout::CrossH})
            if (auto s = parseSize(a, l))
                if (s->x < 1 || s->y < 1) __builtin_trap();
        (void)parseTriple(a);
        try {
            (void)layoutOption(a, "--to");
        } catch (const UsageError&) {
        }
        try {
            (void)filterOption(a, "--filter");
        } catch (const UsageError&) {
        }
    }
    for (const Command& c : commands()) {
        CLI::App app{c.name};
        auto run = c.setup(app);
        std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses a reversed list
        try {
            app.parse(reversed);
        } catch (const CLI::ParseError&) {
        } catch (const UsageError&) {
        }
        (void)run;
    }
    return 0;
}
