// The Cassandra reader: every shared benchmark, the format's corners, and
// the broken-file corpus in tests/pomdp/bad (each file's first line says
// "# expect: LINE:COL").

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "broken_files.hpp"
#include "semap/core/error.hpp"
#include "semap/pomdp/io.hpp"

namespace fs = std::filesystem;
using namespace semap;
using namespace semap::pomdp;

namespace {

struct Expected {
  const char* file;
  int states, actions, observations;
};

const Expected kBenchmarks[] = {
    {"tiger.95.POMDP", 2, 3, 2},       {"paint.95.POMDP", 4, 4, 2},
    {"stand-tiger.95.POMDP", 4, 4, 4}, {"parr95.95.POMDP", 7, 3, 6},
    {"shuttle.95.POMDP", 8, 3, 5},     {"4x3.95.POMDP", 11, 4, 6},
    {"cheese.95.POMDP", 11, 4, 7},     {"mini-hall2.POMDP", 13, 3, 9},
    {"network.POMDP", 7, 4, 2},        {"RockSample_4_4.pomdp", 257, 9, 2},
    {"tiger-grid.POMDP", 36, 5, 17},   {"hallway.POMDP", 60, 5, 21},
    {"hallway2.POMDP", 92, 5, 17},     {"TagAvoid.pomdp", 870, 5, 30},
    {"RockSample_5_7.pomdp", 3201, 12, 2},
};

std::string benchmarkDir() { return std::string(SEMAP_SHARED_DIR) + "/benchmarks/pomdp"; }

std::string parseError(const std::string& text, const std::string& name = "t.pomdp") {
  try {
    parsePomdp(text, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kTiger = R"(# the tiger problem
discount: 0.95
values: reward
states: tiger-left tiger-right
actions: listen open-left open-right
observations: tiger-left tiger-right
start: uniform
T: listen
identity
T: open-left
uniform
T: open-right
uniform
O: listen
0.85 0.15
0.15 0.85
O: open-left
uniform
O: open-right
uniform
R: listen : * : * : * -1
R: open-left : tiger-left : * : * -100
R: open-left : tiger-right : * : * 10
R: open-right : tiger-left : * : * 10
R: open-right : tiger-right : * : * -100
)";

}  // namespace

TEST(PomdpReader, EveryBenchmarkReadsWithItsSizes) {
  for (const auto& e : kBenchmarks) {
    SCOPED_TRACE(e.file);
    const auto start = std::chrono::steady_clock::now();
    Model m = readPomdpFile(benchmarkDir() + "/" + e.file);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(m.numStates(), e.states);
    EXPECT_EQ(m.numActions(), e.actions);
    EXPECT_EQ(m.numObservations(), e.observations);
    EXPECT_DOUBLE_EQ(m.discount, 0.95);
    EXPECT_NO_THROW(m.validate(1e-9));
    std::cout << "  " << e.file << ": " << m.numStates() << " states read in " << seconds << " s\n";
  }
}

TEST(PomdpReader, EveryFileInTheBenchmarkFolderReads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(benchmarkDir())) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".pomdp" && ext != ".POMDP") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(readPomdpFile(entry.path().string()).validate(1e-9));
    ++count;
  }
  EXPECT_GE(count, 15);
}

TEST(PomdpReader, ABareCarriageReturnEndsALine) {
  // old Mac line ends (found by fuzzing): the error was reported at 1:53, and a
  // '#' comment on the first line swallowed the whole file
  const std::string e = parseError("discount: 0.95\rstates: 2\ractions: 1\robservations: 1\rstart: 0.4 0.5\r");
  EXPECT_NE(e.find("t.pomdp:5:1: error: the start distribution sums to 0.9"), std::string::npos) << e;
  EXPECT_NE(e.find("\n  start: 0.4 0.5\n"), std::string::npos) << "the quoted line is line 5: " << e;
  std::string tiger = std::string("# a comment\r\n") + kTiger;  // CRLF and LF still mean one line end each
  std::string cr;
  for (char c : std::string(kTiger)) cr += c == '\n' ? '\r' : c;
  Model lf = parsePomdp(kTiger, "tiger");
  Model mac = parsePomdp("# a comment\r" + cr, "tiger");
  EXPECT_EQ(mac.numStates(), lf.numStates());
  EXPECT_EQ(mac.numActions(), lf.numActions());
  EXPECT_TRUE(mac.reward.isApprox(lf.reward));
  EXPECT_NO_THROW(parsePomdp(tiger, "tiger"));
  // a UTF-8 byte-order mark before the first word (an editor's) is no token
  const Model bom = parsePomdp("\xEF\xBB\xBF" + std::string(kTiger), "tiger");
  EXPECT_TRUE(bom.reward.isApprox(lf.reward));
}

TEST(PomdpReader, TigerByHand) {
  Model m = parsePomdp(kTiger, "dir/tiger.pomdp");
  EXPECT_EQ(m.name, "tiger");
  ASSERT_EQ(m.numStates(), 2);
  EXPECT_EQ(m.stateNames[1], "tiger-right");
  EXPECT_EQ(m.actionNames[2], "open-right");
  EXPECT_DOUBLE_EQ(m.transition[0].coeff(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(m.transition[0].coeff(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(m.transition[1].coeff(1, 0), 0.5);
  EXPECT_DOUBLE_EQ(m.observation[0].coeff(1, 1), 0.85);
  EXPECT_DOUBLE_EQ(m.reward(0, 0), -1);
  EXPECT_DOUBLE_EQ(m.reward(0, 1), -100);
  EXPECT_DOUBLE_EQ(m.reward(1, 1), 10);
  EXPECT_DOUBLE_EQ(m.initialBelief[0], 0.5);
}

TEST(PomdpReader, TigerFileMatchesTheHandWrittenOne) {
  Model a = parsePomdp(kTiger, "tiger");
  Model b = readPomdpFile(benchmarkDir() + "/tiger.95.POMDP");
  EXPECT_TRUE(a.reward.isApprox(b.reward));
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(Eigen::MatrixXd(a.transition[k]).isApprox(Eigen::MatrixXd(b.transition[k])));
    EXPECT_TRUE(Eigen::MatrixXd(a.observation[k]).isApprox(Eigen::MatrixXd(b.observation[k])));
  }
}

TEST(PomdpReader, CostNegatesAndLaterEntriesOverwrite) {
  Model m = parsePomdp(R"(discount: 0.9
values: cost
states: 3
actions: a b
observations: x y
start include: 0 2
T: * : * : * 0.0
T: * : * : 1 1.0
T: b : 2
0.2 0.3 0.5
T: b : 2 : 0 0.5
T: b : 2 : 2 0.2
O: * : * : x 1
O: b : 1
0.25 0.75
R: * : * : * : * 2
R: b : 0 : * : * 4
)",
                       "m");
  EXPECT_DOUBLE_EQ(m.initialBelief[0], 0.5);
  EXPECT_DOUBLE_EQ(m.initialBelief[1], 0.0);
  EXPECT_DOUBLE_EQ(m.transition[0].coeff(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(m.transition[1].coeff(2, 0), 0.5);
  EXPECT_DOUBLE_EQ(m.transition[1].coeff(2, 1), 0.3);
  EXPECT_DOUBLE_EQ(m.transition[1].coeff(2, 2), 0.2);
  EXPECT_DOUBLE_EQ(m.observation[1].coeff(1, 1), 0.75);
  EXPECT_DOUBLE_EQ(m.observation[1].coeff(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(m.reward(0, 0), -2);
  EXPECT_DOUBLE_EQ(m.reward(0, 1), -4);
}

TEST(PomdpReader, RewardsOverNextStateAndObservationAreExpectations) {
  // R(s,a) = sum_{s'} T(s'|s,a) sum_o O(o|s',a) R(s,a,s',o)
  Model m = parsePomdp(R"(discount: 0.5
states: l r
actions: go
observations: u v
start exclude: r
T: go : l
0.25 0.75
T: go : r : r 1
O: go
0.5 0.5
0.1 0.9
R: go : * : * : * 1
R: go : l : r : * 5
R: go : l : r : v 10
R: go : r
1 2
3 4
)",
                       "m");
  EXPECT_DOUBLE_EQ(m.initialBelief[0], 1.0);
  // from l: 0.25*1 + 0.75*(0.1*5 + 0.9*10)
  EXPECT_NEAR(m.reward(0, 0), 0.25 + 0.75 * (0.5 + 9.0), 1e-12);
  // from r: s'=r: 0.1*3 + 0.9*4
  EXPECT_NEAR(m.reward(1, 0), 0.3 + 3.6, 1e-12);
}

// The value range is checked on R(s,a) as reduced: a huge entry that a later
// one overwrites, or that sits on an outcome of probability 0, is no
// reason to refuse the model (it was, audit P); one that counts still is.
TEST(PomdpReader, OnlyTheRewardsThatCountAreCheckedForRange) {
  const std::string head =
      "discount: 0.95\nstates: a b\nactions: go\nobservations: x y\nT: go identity\n"
      "O: go : * : x 1\n";
  Model over = parsePomdp(head + "R: go : * : * : * 1e300\nR: go : * : * : * 1\n", "over");
  EXPECT_DOUBLE_EQ(over.reward(0, 0), 1.0);
  Model impossible = parsePomdp(head + "R: go : * : * : * 10\nR: go : a : * : y 1e300\n", "impossible");
  EXPECT_DOUBLE_EQ(impossible.reward(0, 0), 10.0) << "y never happens";
  try {
    parsePomdp(head + "R: go : a : * : x 1e300\n", "counts");
    FAIL() << "a reward of 1e300 that counts was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("counts:7:19: error: rewards up to 1e+300"), std::string::npos) << e.what();
  }
}

TEST(PomdpReader, RowsSlightlyOffAreRenormalised) {
  Model m = parsePomdp(R"(discount: 0.95
states: 2
actions: 1
observations: 1
start: 0.500005 0.5
T: 0
0.5 0.50001
0 1
O: 0 : * : 0 1
)",
                       "m");
  EXPECT_NEAR(m.initialBelief.sum(), 1.0, 1e-15);
  EXPECT_NEAR(m.transition[0].coeff(0, 0) + m.transition[0].coeff(0, 1), 1.0, 1e-15);
}

TEST(PomdpReader, ADistributionOffByMoreNamesActionStateAndSum) {
  std::string err = parseError(R"(discount: 0.95
states: left right
actions: stay
observations: o
T: stay : left : left 0.7
T: stay : left : right 0.2
T: stay : right : right 1
O: stay : * : o 1
)");
  EXPECT_NE(err.find("t.pomdp:6:1: error: T(a=stay, s=left) sums to 0.9"), std::string::npos) << err;
  EXPECT_NE(err.find("T: stay : left : right 0.2\n  ^"), std::string::npos) << err;
}

TEST(PomdpReader, MissingFileNamesIt) {
  try {
    readPomdpFile("/nonexistent/x.pomdp");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.pomdp"), std::string::npos);
  }
}

TEST(PomdpReader, UnknownNamesGetAHint) {
  std::string err = parseError(std::string(kTiger) + "T: lisen : * : * 0.5\n");
  EXPECT_NE(err.find("unknown action 'lisen'"), std::string::npos) << err;
  EXPECT_NE(err.find("did you mean 'listen'?"), std::string::npos) << err;
}

// Every file in tests/pomdp/bad starts with "# expect: LINE:COL <text in the message>".
TEST(PomdpReader, BrokenFilesAreRejectedAtTheRightPlace) {
  const int count = fixtures::expectEveryFileRefusedWhereItSays(std::string(SEMAP_SOURCE_DIR) + "/tests/pomdp/bad",
                                                                ".pomdp", std::regex("# expect: (\\d+):(\\d+) (.*)$"),
                                                                [](const std::string& path) { readPomdpFile(path); });
  EXPECT_GE(count, 10);
}
