// Scenario loader input bounds (sitl/scenario/src/limits.cpp): what would exhaust the
// host is refused before toml++ parses it or anything runs, with `file:key: message`;
// --allow-large / FCSWARM_ALLOW_LARGE lifts the size limits, not the nesting or the ids.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "../../sitl/common/fc_bus.h"
#include "scenario_test.hpp"

using namespace fcswarm;

namespace {

const std::string kCubic = "sitl/scenarios/cubic.toml";

std::string replaced(std::string text, const std::string& from, const std::string& to)
{
    const std::size_t at = text.find(from);
    ck_assert_msg(at != std::string::npos, "'%s' not in the text", from.c_str());
    return text.replace(at, from.size(), to);
}

std::string all_replaced(std::string text, const std::string& from, const std::string& to)
{
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
        text.replace(at, from.size(), to);
    return text;
}

// cubic.toml's text, its key file named by an absolute path: the text is parsed under
// other names and written elsewhere
std::string cubic_text()
{
    const std::string key = std::filesystem::absolute("sitl/scenarios/test-only.key").string();
    return replaced(read_text(kCubic), "key_file = \"test-only.key\"", "key_file = \"" + key + "\"");
}

std::string with_run(const std::string& duration, const std::string& dt = "0.01")
{
    std::string t = replaced(cubic_text(), "duration_s = 200.0", "duration_s = " + duration);
    return replaced(t, "dt_s = 0.01", "dt_s = " + dt);
}

// The error of parse_scenario (with opt), or "" when the text was accepted.
std::string error_of(const std::string& text, LoadOptions opt = LoadOptions{})
{
    try {
        parse_scenario(text, "x.toml", opt);
    } catch (const ScenarioError& e) {
        return e.what();
    }
    return "";
}

void expect_refused(const std::string& text, const std::string& prefix, const std::string& phrase)
{
    const std::string e = error_of(text);
    ck_assert_msg(e.compare(0, prefix.size(), prefix) == 0 && e.find(phrase) != std::string::npos,
                  "want '%s...%s', got '%s'", prefix.c_str(), phrase.c_str(), e.c_str());
}

LoadOptions large()
{
    LoadOptions o;
    o.allow_large = true;
    return o;
}

}  // namespace

// A 50,000-component dotted key overflowed toml++'s stack (segfault) in fcswarm-scenario,
// -batch and -plant: refused before toml++ sees it, with its line.
START_TEST(deep_dotted_key_is_refused_before_parsing)
{
    std::string key = "a";
    for (int i = 0; i < 50000; ++i) key += ".a";
    const std::string text = cubic_text() + "\n" + key + " = 1\n";
    const std::string line = std::to_string(std::count(text.begin(), text.end(), '\n'));
    expect_refused(text, "x.toml:" + line + ":1: ", "nested deeper than 64 levels");
    ck_assert_str_eq(error_of(text, large()).c_str(), error_of(text).c_str());  // not liftable
    // [ ] and { } nesting and table headers count too
    expect_refused(cubic_text() + "\nx = " + std::string(20000, '[') + std::string(20000, ']') + "\n",
                   "x.toml:", "nested deeper");
    expect_refused(cubic_text() + "\n[" + key + "]\n", "x.toml:", "nested deeper");
    expect_refused(cubic_text() + "\nx = " + all_replaced(std::string(20000, '{'), "{", "{a=") + "\n",
                   "x.toml:", "nested deeper");
}
END_TEST

// Dots in numbers, strings and comments are not nesting; 64 levels are still parsed.
START_TEST(dots_in_values_strings_and_comments_are_not_nesting)
{
    std::string dots(5000, '.');
    const std::string text = cubic_text() + "\n# " + dots + "\n";
    ck_assert_str_eq(error_of(text).c_str(), "");
    const std::string in_string = replaced(cubic_text(), "name = \"cubic\"", "name = \"cubic\" # \"" + dots);
    ck_assert_str_eq(error_of(in_string).c_str(), "");
    std::string key = "a";
    for (int i = 1; i < 64; ++i) key += ".a";  // 64 components: at the limit, a TOML key
    const std::string e = error_of(cubic_text() + "\n" + key + " = 1\n");
    ck_assert_msg(e.find("unknown key") != std::string::npos, "%s", e.c_str());  // parsed, then refused
}
END_TEST

START_TEST(steps_and_the_log_they_imply_are_bounded)
{
    // duration_s = 1e15 and dt_s = 1e-9 were accepted and the batch wrote GBs
    expect_refused(with_run("1e15"), "x.toml:run.duration_s: ", "more than 1e+07");
    expect_refused(with_run("200.0", "1e-9"), "x.toml:run.duration_s: ", "2e+11 steps, more than 1e+07");
    // under the step limit, over the log limit: 12 UAVs x 3e5 steps = 2.7 GB
    expect_refused(with_run("3000.0"), "x.toml:run.duration_s: ", "imply a log of 2728 MB, more than 2147 MB");
    ck_assert(error_of(with_run("3000.0")).find("FCSWARM_ALLOW_LARGE=1") != std::string::npos);
    // what the canonical 200 s run needs is far inside; the override lifts both limits
    ck_assert_str_eq(error_of(with_run("2000.0")).c_str(), "");
    ck_assert_str_eq(error_of(with_run("3000.0"), large()).c_str(), "");
    ck_assert_str_eq(error_of(with_run("200000.0"), large()).c_str(), "");
}
END_TEST

START_TEST(line_and_file_size_are_bounded)
{
    const std::string long_line = cubic_text() + "\n# " + std::string(70000, 'x') + "\n";
    expect_refused(long_line, "x.toml:", "line longer than 65536 bytes");
    ck_assert_str_eq(error_of(long_line, large()).c_str(), "");
    std::string big = cubic_text();
    while (big.size() <= (1u << 20)) big += "# " + std::string(1000, 'y') + "\n";
    expect_refused(big, "x.toml:", "file larger than 1048576 bytes");
    ck_assert_str_eq(error_of(big, large()).c_str(), "");
    // load_scenario reads no more than the limit + 1 byte of a file that never ends
    try {
        load_scenario("/dev/zero", LoadOptions{});
        ck_abort_msg("/dev/zero was accepted");
    } catch (const ScenarioError& e) {
        ck_assert_msg(std::string(e.what()).find("file larger than") != std::string::npos, "%s", e.what());
    }
}
END_TEST

// UAV id 600 passed `check` and `batch` and was refused by `run` only after the logger
// and the nodes had started; the bus now carries the firmware's whole id range
// (FC_BUS_MAX_ID = 65535: the UAV is the group address, not a port), and the loader
// refuses what lies outside it in every mode.
START_TEST(uav_ids_must_fit_the_bus)
{
    auto with_id = [](const std::string& id) {
        std::string t = replaced(cubic_text(), "\nid = 12\n", "\nid = " + id + "\n");
        return all_replaced(all_replaced(t, "[12,", "[" + id + ","), ", 12]", ", " + id + "]");
    };
    ck_assert_int_eq(FC_BUS_MAX_ID, 65535);
    ck_assert_str_eq(error_of(with_id("600")).c_str(), "");
    ck_assert_str_eq(error_of(with_id("1000")).c_str(), "");
    ck_assert_str_eq(error_of(with_id("65535")).c_str(), "");
    const std::string e = error_of(with_id("65536"));
    ck_assert_msg(e.find("x.toml:uav[11].id") != std::string::npos && e.find("65535") != std::string::npos, "%s",
                  e.c_str());
    const std::string lifted = error_of(with_id("65536"), large());
    ck_assert_str_eq(lifted.c_str(), e.c_str());  // not liftable
}
END_TEST

// `fcswarm-scenario check` refuses what a run would (exit 1), --allow-large lifts.
START_TEST(check_refuses_what_run_would)
{
    const char* c = std::getenv("FCSWARM_SCENARIO_CLI");
    const std::string cli = c != nullptr ? c : "build/host/sitl/fcswarm-scenario";
    const std::string path = "build/host/tests/sitl/limits_3000s.toml";
    std::ofstream(path) << with_run("3000.0");
    auto status = [](const std::string& cmd) {
        const int st = std::system((cmd + " >/dev/null 2>&1").c_str());
        return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    };
    ck_assert_int_eq(status(cli + " check " + path), 1);
    ck_assert_int_eq(status(cli + " check --allow-large " + path), 0);
    ck_assert_int_eq(status("FCSWARM_ALLOW_LARGE=1 " + cli + " check " + path), 0);
    ck_assert_int_eq(status(cli + " check --allow-larger " + path), 2);
}
END_TEST

Suite* scenario_limits_suite()
{
    Suite* s = suite_create("scenario_limits");
    TCase* tc = tcase_create("limits");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, deep_dotted_key_is_refused_before_parsing);
    tcase_add_test(tc, dots_in_values_strings_and_comments_are_not_nesting);
    tcase_add_test(tc, steps_and_the_log_they_imply_are_bounded);
    tcase_add_test(tc, line_and_file_size_are_bounded);
    tcase_add_test(tc, uav_ids_must_fit_the_bus);
    tcase_add_test(tc, check_refuses_what_run_would);
    suite_add_tcase(s, tc);
    return s;
}
