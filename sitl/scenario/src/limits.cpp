// Input bounds of the scenario loader (limits.hpp, sitl/scenario/README.md "Limits").
#include "limits.hpp"

#include <cmath>
#include <cstdlib>
#include <cctype>
#include <cstring>
#include <optional>
#include <sstream>

#include "../../common/fc_bus.h"

namespace fcswarm {

LoadOptions LoadOptions::from_environment()
{
    LoadOptions o;
    const char* v = std::getenv("FCSWARM_ALLOW_LARGE");
    o.allow_large = v != nullptr && std::strcmp(v, "1") == 0;
    if (const char* k = std::getenv("FCSWARM_KEY_FILE")) o.key_file = k;
    return o;
}

namespace limits {

namespace {

// Far above any scenario of this project (the canonical files are < 10 kB, their
// deepest key has 3 components), far below what exhausts a host.
constexpr std::size_t kMaxFileBytes = 1u << 20;  // 1 MiB (also copied into run_info START)
constexpr std::size_t kMaxLineBytes = 1u << 16;  // 64 KiB
// Not liftable: toml++ recurses once per level; 64 levels are a few kB of stack.
constexpr int kMaxDepth = 64;
constexpr double kMaxSteps = 1e7;                   // 10^5 s at dt = 0.01 s
constexpr double kMaxLogBytes = 2.0 * (1u << 30);   // 2 GiB, ~11 canonical 200 s cubic runs

// Log bytes per step, from lcmtypes/ and the LCM event-log framing (28 bytes + the
// channel name per event): per UAV telemetry_t 266 + 35, command_t 44 + 35 and its
// uav_truth_t 366 in the truth record; per step the truth record's own 141. (A 12-UAV
// cubic log of 2000 steps: 18.19 MB predicted, 18.26 MB written with the start-up
// records.)
constexpr double kLogBytesPerUavStep = 746.0;
constexpr double kLogBytesPerStep = 141.0;

[[noreturn]] void refuse(const std::string& file, const std::string& key, const std::string& msg,
                         std::uint32_t line = 0)
{
    if (key.empty())  // a place in the text: `file:LINE:1: message`, as a syntax error
        throw ScenarioError(file, "", msg, line, line > 0 ? 1 : 0);
    throw ScenarioError(file, key, line > 0 ? msg + " (line " + std::to_string(line) + ")" : msg, line);
}

std::string num(double v)
{
    std::ostringstream o;
    o << v;
    return o.str();
}

const char* kOverride = "; set FCSWARM_ALLOW_LARGE=1 (or fcswarm-scenario --allow-large) if you mean it";

}  // namespace

std::uintmax_t read_limit(const LoadOptions& opt)
{
    return opt.allow_large ? static_cast<std::uintmax_t>(-1) : kMaxFileBytes + 1;
}

void check_text(const std::string& text, const std::string& file, const LoadOptions& opt)
{
    if (!opt.allow_large && text.size() > kMaxFileBytes)
        refuse(file, "", "file larger than " + std::to_string(kMaxFileBytes) + " bytes" + kOverride);
    // A small TOML lexer: strings and comments are skipped, so that only structure counts.
    enum State { Normal, Comment, Basic, Literal, MlBasic, MlLiteral } st = Normal;
    int nest = 0;          // [ ] { } open now
    int key_dots = 0;      // dots in the key part of this line
    bool in_value = false; // after the line's '=' (dots there are numbers)
    std::uint32_t line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '\n') {
            if (!opt.allow_large && i - line_start > kMaxLineBytes)
                refuse(file, "", "line longer than " + std::to_string(kMaxLineBytes) + " bytes" + kOverride, line);
            ++line;
            line_start = i + 1;
            key_dots = 0;
            if (st == Comment || st == Basic || st == Literal) st = Normal;
            if (nest == 0) in_value = false;
            continue;
        }
        switch (st) {
        case Comment: continue;
        case Basic:
            if (c == '\\') ++i;
            else if (c == '"') st = Normal;
            continue;
        case Literal:
            if (c == '\'') st = Normal;
            continue;
        case MlBasic:
            if (c == '\\') ++i;
            else if (text.compare(i, 3, "\"\"\"") == 0) { st = Normal; i += 2; }
            continue;
        case MlLiteral:
            if (text.compare(i, 3, "'''") == 0) { st = Normal; i += 2; }
            continue;
        case Normal: break;
        }
        if (c == '#') st = Comment;
        else if (text.compare(i, 3, "\"\"\"") == 0) { st = MlBasic; i += 2; }
        else if (text.compare(i, 3, "'''") == 0) { st = MlLiteral; i += 2; }
        else if (c == '"') st = Basic;
        else if (c == '\'') st = Literal;
        else if (c == '=' && nest == 0) in_value = true;
        else if (c == '[' || c == '{') ++nest;
        else if ((c == ']' || c == '}') && nest > 0) --nest;
        else if (c == '.' && (!in_value || (nest > 0 && !std::isdigit(static_cast<unsigned char>(text[i + 1])))))
            ++key_dots;  // a key's separator (in a header, a line's key, an inline table's key)
        if (nest + key_dots + 1 > kMaxDepth)
            refuse(file, "", "nested deeper than " + std::to_string(kMaxDepth) +
                                 " levels (dotted-key components and [ ] / { } nesting)", line);
    }
    if (!opt.allow_large && text.size() - line_start > kMaxLineBytes)
        refuse(file, "", "line longer than " + std::to_string(kMaxLineBytes) + " bytes" + kOverride, line);
}

void check_table(const toml::table& root, const std::string& file, const LoadOptions& opt)
{
    const toml::table* run = root["run"].as_table();
    if (run == nullptr || opt.allow_large) return;  // the loader says what is missing
    const std::optional<double> duration = (*run)["duration_s"].value<double>();
    const std::optional<double> dt = (*run)["dt_s"].value<double>();
    if (!duration || !dt || !(*duration > 0) || !(*dt > 0) || !std::isfinite(*duration)) return;
    const double steps = *duration / *dt;
    const std::uint32_t line = (*run)["duration_s"].node()->source().begin.line;
    if (steps > kMaxSteps)
        refuse(file, "run.duration_s",
               num(*duration) + " s at dt_s = " + num(*dt) + " s is " + num(steps) + " steps, more than " +
                   num(kMaxSteps) + kOverride,
               line);
    const toml::array* uavs = root["uav"].as_array();
    const double n = uavs != nullptr ? static_cast<double>(uavs->size()) : 0.0;
    const double bytes = steps * (kLogBytesPerStep + n * kLogBytesPerUavStep);
    if (bytes > kMaxLogBytes)
        refuse(file, "run.duration_s",
               num(steps) + " steps of " + num(n) + " UAVs imply a log of " + num(std::round(bytes / 1e6)) +
                   " MB, more than " + num(std::round(kMaxLogBytes / 1e6)) + " MB" + kOverride,
               line);
}

void check_built(const Scenario& sc, const std::string& file)
{
    for (std::size_t i = 0; i < sc.size(); ++i) {
        const int id = static_cast<int>(sc.controllers[i].id);
        if (id < 1 || id > FC_BUS_MAX_ID)
            refuse(file, "uav[" + std::to_string(i) + "].id",
                   std::to_string(id) + " cannot be on the bus: UAV ids are 1 .. " + std::to_string(FC_BUS_MAX_ID) +
                       " (sitl/common/fc_bus.h)");
    }
}

}  // namespace limits
}  // namespace fcswarm
