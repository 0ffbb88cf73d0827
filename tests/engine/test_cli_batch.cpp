// `sens propagate --batch FILE`, run as the real command: one JSON object with
// a results array in input order whose elements are, key for key and bit for bit, what single
// `sens propagate` runs give; absent columns taken from the command line; a failing row with its
// status and exit code 2; malformed files refused before any work, naming the line and the column,
// with nothing written.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "cli_test_support.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens::test;

// A double as the CLI reads it back exactly.
std::string exact(double v) { return fmt::format("{:.17g}", v); }

// The seed orbit's state perturbed by row (up to 1 km, 1 m/s).
std::vector<double> perturbed_state(int row) {
  std::vector<double> x = sens_test::seed_state();
  for (std::size_t k = 0; k < 6; ++k) x[k] += (k < 3 ? 1.0 : 1e-3) * std::sin(0.5 + 1.3 * row + 0.7 * k);
  return x;
}

std::string state_text(const std::vector<double>& x) {
  std::string s;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (k) s += ',';
    s += exact(x[k]);
  }
  return s;
}

const std::string tof = exact(sens_test::seed_period());

std::vector<std::string> batch_args(const std::string& file, std::vector<std::string> more) {
  std::vector<std::string> a = {"propagate", "--model", "two_body", "--backend", "dual", "--batch", file};
  for (auto& e : more) a.push_back(std::move(e));
  return a;
}

// The single propagation's JSON without its timing.
nlohmann::json untimed(nlohmann::json j) {
  j.erase("seconds");
  return j;
}

TEST(CliBatch, CsvRowsEqualSinglePropagationsKeyForKey) {
  TempDir dir;
  std::string csv = "x,y,z,vx,vy,vz\n";
  for (int i = 0; i < 12; ++i) {
    csv += state_text(perturbed_state(i));
    csv += '\n';
  }
  write_file(dir / "rows.csv", csv);
  const CliRun r = run_cli(batch_args("rows.csv", {"--tof", tof, "--json", "out.json", "--threads", "2"}), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out,
            "model two_body  backend dual  order 1  batch rows.csv (12 rows, 2 threads): 12 succeeded, 0 failed\n");
  const auto j = parse_json(read_file(dir / "out.json"));
  EXPECT_EQ(j["rows"], 12);
  EXPECT_EQ(j["succeeded"], 12);
  EXPECT_EQ(j["failed"], 0);
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["format"], "csv");
  ASSERT_EQ(j["results"].size(), 12u);
  for (int i : {0, 5, 11}) {  // single runs are ~20 ms each: three of them
    const CliRun s = run_cli({"propagate", "--model", "two_body", "--backend", "dual", "--state",
                              state_text(perturbed_state(i)), "--tof", tof, "--json", "-"},
                             dir.path());
    ASSERT_EQ(s.exit_code, 0) << s.err;
    EXPECT_EQ(untimed(j["results"][static_cast<std::size_t>(i)]), untimed(parse_json(s.out))) << "row " << i + 1;
  }
  // In input order, and the rows differ.
  EXPECT_EQ(j["results"][3]["x0"].get<std::vector<double>>(), perturbed_state(3));
  EXPECT_NE(j["results"][3]["xf"], j["results"][4]["xf"]);
}

TEST(CliBatch, JsonArrayOfStatesGivesTheSameResultsAsCsvAndThreadsDoNotMatter) {
  TempDir dir;
  std::string csv = "vz,vy,vx,z,y,x\n";  // any column order
  std::string json = "[";
  for (int i = 0; i < 6; ++i) {
    const auto x = perturbed_state(i);
    csv += fmt::format("{},{},{},{},{},{}\n", exact(x[5]), exact(x[4]), exact(x[3]), exact(x[2]), exact(x[1]),
                       exact(x[0]));
    json += i ? ",[" : "[";
    json += state_text(x);
    json += ']';
  }
  json += "]";
  write_file(dir / "rows.csv", csv);
  write_file(dir / "rows.json", json);
  ASSERT_EQ(run_cli(batch_args("rows.csv", {"--tof", tof, "--json", "a.json", "--threads", "1"}), dir.path()).exit_code,
            0);
  ASSERT_EQ(
      run_cli(batch_args("rows.json", {"--tof", tof, "--json", "b.json", "--threads", "3"}), dir.path()).exit_code, 0);
  const auto a = parse_json(read_file(dir / "a.json")), b = parse_json(read_file(dir / "b.json"));
  ASSERT_EQ(a["results"].size(), 6u);
  ASSERT_EQ(b["results"].size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(untimed(a["results"][i]), untimed(b["results"][i])) << "row " << i;
  EXPECT_EQ(b["format"], "json");
}

TEST(CliBatch, AbsentColumnsTakeTheCommandLineValues) {
  TempDir dir;
  // x and tof per row; the rest of the state from --state, t0 from --t0.
  write_file(dir / "rows.csv", "tof,x\n100,7000\n200,7100\n");
  const CliRun r = run_cli({"propagate", "--model", "two_body", "--backend", "variational", "--batch", "rows.csv",
                            "--state", "7000,1,2,0,7.5,1", "--t0", "10", "--order", "0", "--json", "-"},
                           dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = parse_json(r.out);
  ASSERT_EQ(j["results"].size(), 2u);
  EXPECT_EQ(j["results"][0]["x0"].get<std::vector<double>>(), (std::vector<double>{7000, 1, 2, 0, 7.5, 1}));
  EXPECT_EQ(j["results"][1]["x0"].get<std::vector<double>>(), (std::vector<double>{7100, 1, 2, 0, 7.5, 1}));
  EXPECT_EQ(j["results"][0]["t0"], 10.0);
  EXPECT_EQ(j["results"][0]["tf"], 110.0);
  EXPECT_EQ(j["results"][1]["tf"], 210.0);
  EXPECT_FALSE(j["results"][0].contains("stm"));
}

TEST(CliBatch, AFailingRowHasItsStatusAndTheOthersAreWrittenWithExitCodeTwo) {
  TempDir dir;
  write_file(dir / "rows.csv", fmt::format("x,y,z,vx,vy,vz\n{}\n0,0,0,0,0,0\n{}\n", state_text(perturbed_state(0)),
                                           state_text(perturbed_state(2))));
  const CliRun r = run_cli(batch_args("rows.csv", {"--tof", tof, "--json", "out.json"}), dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.out.find("2 succeeded, 1 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("row 2: non-finite: "), std::string::npos) << r.out;
  const auto j = parse_json(read_file(dir / "out.json"));
  ASSERT_EQ(j["results"].size(), 3u);
  EXPECT_EQ(j["results"][0]["status"], "success");
  EXPECT_EQ(j["results"][1]["status"], "non-finite");
  EXPECT_NE(j["results"][1]["message"].get<std::string>().find("non-finite"), std::string::npos);
  EXPECT_EQ(j["results"][2]["status"], "success");
  EXPECT_EQ(j["failed"], 1);
}

TEST(CliBatch, TooManyStepsInEveryRowIsAStatusNotAnError) {
  TempDir dir;
  write_file(dir / "rows.json",
             fmt::format("[[{}],[{}]]", state_text(perturbed_state(0)), state_text(perturbed_state(1))));
  const CliRun r = run_cli(batch_args("rows.json", {"--tof", tof, "--max-steps", "3", "--json", "-"}), dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const auto j = parse_json(r.out);
  for (const auto& row : j["results"]) EXPECT_EQ(row["status"], "too many steps") << row.dump();
}

struct Malformed {
  std::string name, text, message;
};

TEST(CliBatch, MalformedFilesAreRefusedNamingLineAndColumnAndNothingIsWritten) {
  const std::string good = state_text(perturbed_state(0));
  const std::vector<Malformed> cases = {
      {"empty.csv", "",
       "--batch empty.csv: the file is empty; expected a header row naming the columns (x, y, z, vx, vy, vz, tof, "
       "t0)"},
      {"count.csv", fmt::format("x,y,z,vx,vy,vz\n{}\n1,2,3\n", good),
       "--batch count.csv: line 3 (row 2) has 3 cells, but the header names 6 columns"},
      {"text.csv", fmt::format("x,y,z,vx,vy,vz\n{}\n1,2,3,4,five,6\n", good),
       "--batch text.csv: line 3 (row 2), column 'vy': 'five' is not a decimal number"},
      {"nan.csv", "x,y,z,vx,vy,vz\n1,2,3,4,5,nan\n",
       "--batch nan.csv: line 2 (row 1), column 'vz': 'nan' is not a decimal number"},
      {"inf.csv", fmt::format("tof,x,y,z,vx,vy,vz\ninf,{}\n", good),
       "--batch inf.csv: line 2 (row 1), column 'tof': 'inf' is not a decimal number"},
      {"emptycell.csv", "x,y,z,vx,vy,vz\n1,2,,4,5,6\n",
       "--batch emptycell.csv: line 2 (row 1), column 'z': expected a number, but an empty value was given"},
      {"unknown.csv", fmt::format("x,y,z,vx,vy,w\n{}\n", good),
       "--batch unknown.csv: line 1, column 6: unknown column name 'w'; model 'two_body' accepts x, y, z, vx, vy, vz, "
       "tof, t0"},
      {"twice.csv", fmt::format("x,y,z,vx,vy,vz,y\n{},1\n", good),
       "--batch twice.csv: line 1: column 'y' is given twice (columns 2 and 7)"},
      {"missing.csv", "x,y,z,vx,vy\n1,2,3,4,5\n",
       "--batch missing.csv: state column 'vz' is missing, and neither --state nor --elements gives it"},
      {"header.csv", "x,y,z,vx,vy,vz\n", "--batch header.csv: the file has a header row but no rows of problems"},
      {"short.json", fmt::format("[[{}],[1,2,3]]", good),
       "--batch short.json: row 2 (element 1 of the array) is an array of 3; expected an array of 6 numbers (x, y, z, "
       "vx, vy, vz)"},
      {"string.json", "[[1,2,3,4,5,\"6\"]]",
       "--batch string.json: row 1, column 6 ('vz'): expected a number, but a string was given"},
  };
  for (const auto& c : cases) {
    TempDir dir;
    write_file(dir / c.name, c.text);
    write_file(dir / "out.json", "old\n");
    const CliRun r = run_cli(batch_args(c.name, {"--tof", tof, "--json", "out.json"}), dir.path());
    EXPECT_EQ(r.exit_code, 1) << c.name;
    std::string expected = "sens: error: ";
    expected += c.message;
    expected += '\n';
    EXPECT_EQ(r.err, expected) << c.name;
    EXPECT_EQ(r.out, "") << c.name;
    EXPECT_EQ(read_file(dir / "out.json"), "old\n") << c.name;
    auto entries = dir.entries();
    std::sort(entries.begin(), entries.end());
    auto expected_entries = std::vector<std::string>{c.name, "out.json"};
    std::sort(expected_entries.begin(), expected_entries.end());
    EXPECT_EQ(entries, expected_entries) << c.name;
  }
}

TEST(CliBatch, InvalidJsonIsRefusedWithItsOffset) {
  TempDir dir;
  write_file(dir / "bad.json", "[[1,2,3,4,5,NaN]]");
  const CliRun r = run_cli(batch_args("bad.json", {"--tof", "10", "--json", "out.json"}), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("sens: error: --batch bad.json: not valid JSON at byte 13", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.json"));
}

TEST(CliBatch, ThreadsMustBeAPositiveIntegerAndBelongToBatch) {
  TempDir dir;
  write_file(dir / "rows.csv", "x,y,z,vx,vy,vz\n7000,0,0,0,7.5,1\n");
  CliRun r = run_cli(batch_args("rows.csv", {"--tof", "10", "--threads", "0"}), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "sens: error: --threads must be an integer from 1 to 4096, but '0' was given\n");
  r = run_cli(
      {"propagate", "--model", "two_body", "--backend", "dual", "--state", leo_state, "--tof", "10", "--threads", "2"},
      dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "sens: error: --threads is an option of `sens propagate --batch`; give --batch FILE\n");
  r = run_cli({"propagate", "--model", "two_body", "--backend", "dual", "--state", leo_state}, dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "sens: error: --tof is required\n");
}

TEST(CliBatch, ProgressIsDrawnOnStandardErrorAndCleared) {
  TempDir dir;
  std::string csv = "x,y,z,vx,vy,vz\n";
  for (int i = 0; i < 200; ++i) {
    csv += state_text(perturbed_state(i));
    csv += '\n';
  }
  write_file(dir / "rows.csv", csv);
  const CliRun r = run_cli(batch_args("rows.csv", {"--tof", tof, "--progress", "--json", "out.json"}), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("\rsens: batch "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" of 200 rows done ("), std::string::npos) << r.err;
  EXPECT_EQ(r.err.back(), '\r');  // the line is cleared at the end
}

// Ctrl-C during a batch: the rows in flight stop, nothing is written, one line says how far it
// got, the status is 130.
TEST(CliBatch, SigintStopsABatchAndNothingIsWritten) {
  TempDir dir;
  std::string json = "[";
  for (int i = 0; i < 400; ++i) {
    json += i ? ",[" : "[";
    json += state_text(perturbed_state(i));
    json += ']';
  }
  json += "]";
  write_file(dir / "rows.json", json);
  // 400 rows of 10 revolutions at order 2 on one thread: several seconds at least.
  const pid_t pid =
      spawn_cli({"propagate", "--model", "two_body", "--backend", "hyperdual", "--order", "2", "--batch", "rows.json",
                 "--tof", exact(10.0 * sens_test::seed_period()), "--threads", "1", "--progress", "--json", "out.json"},
                dir.path(), dir / "out.txt", dir / "err.txt");
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (read_file(dir / "err.txt").find("sens: batch ") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_exit_status(pid), 130);
  const std::string err = read_file(dir / "err.txt");
  const std::string last = err.substr(err.find_last_of('\r') + 1);
  EXPECT_EQ(last.rfind("sens: interrupted by SIGINT after ", 0), 0u) << err;
  EXPECT_NE(last.find(" of 400 rows; nothing was written\n"), std::string::npos) << err;
  unsigned done = 400;
  ASSERT_EQ(std::sscanf(last.c_str(), "sens: interrupted by SIGINT after %u of 400 rows", &done), 1) << err;
  EXPECT_LT(done, 400u) << "the batch ran to its end after the signal";
  EXPECT_EQ(read_file(dir / "out.txt"), "");
  auto entries = dir.entries();
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, (std::vector<std::string>{"err.txt", "out.txt", "rows.json"}));
}

}  // namespace
