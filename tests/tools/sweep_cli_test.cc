// `floorbench sweep` as a user runs it: a small grid into SQLite, resumed after a stop and after
// SIGKILL with no lost or duplicated rows, a spec change refused, and the plots drawn.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <string>

#include "tests/testing/cli.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;

class SweepCliTest : public test::CliTestBase {
 protected:
  // Rows, distinct (cell, frame) pairs and finished cells in the database.
  static std::array<long long, 3> Counts(const std::string& db_path) {
    sqlite3* db = nullptr;
    // Read-write: after a SIGKILL the first reader must roll back the writer's hot journal.
    EXPECT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    sqlite3_busy_timeout(db, 5000);
    std::array<long long, 3> out{};
    const char* queries[] = {"SELECT COUNT(*) FROM results",
                             "SELECT COUNT(*) FROM (SELECT DISTINCT cell, frame FROM results)",
                             "SELECT COUNT(*) FROM cells"};
    for (int i = 0; i < 3; ++i) {
      sqlite3_stmt* s = nullptr;
      sqlite3_prepare_v2(db, queries[i], -1, &s, nullptr);
      if (sqlite3_step(s) == SQLITE_ROW) out[i] = sqlite3_column_int64(s, 0);
      sqlite3_finalize(s);
    }
    sqlite3_close(db);
    return out;
  }
  static double Scalar(const std::string& db_path, const std::string& sql) {
    sqlite3* db = nullptr;
    sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
    sqlite3_busy_timeout(db, 5000);
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
    const double value = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_double(s, 0) : -1;
    sqlite3_finalize(s);
    sqlite3_close(db);
    return value;
  }
  // 2 heights x 2 pitches x 2 methods = 8 cells of 2 frames.
  std::string Spec(const std::string& name, const std::string& extra = "") const {
    return WriteText(name, R"({"frames": 2, "scale": 0.25, "axes": {"scene": ["office"],
        "height_m": [0.5, 0.7], "pitch_deg": [15, 25], "method": ["a2", "plane"])" +
                               extra + "}}");
  }
};

TEST_F(SweepCliTest, ResumesAfterAStopWithoutLosingOrRepeatingRows) {
  const std::string spec = Spec("grid.json");
  const std::string db = Path("grid.sqlite");
  test::Outcome run = Floorbench("sweep " + spec + " --max-cells 1");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{4, 4, 2}));  // one rendering cell: 2 methods
  run = Floorbench("sweep " + spec);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("2 done"), std::string::npos) << run.out;
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{16, 16, 8}));
  run = Floorbench("sweep " + spec);  // nothing left to do
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{16, 16, 8}));
  EXPECT_GT(Scalar(db, "SELECT MIN(accuracy) FROM results WHERE method = 'plane'"), 0.9);
  EXPECT_EQ(Scalar(db, "SELECT COUNT(DISTINCT pitch_deg) FROM results"), 2);
}

TEST_F(SweepCliTest, SurvivesSigkill) {
  // Large enough to be killed mid-run: 40 renderings of 3 frames at 320x240.
  const std::string spec = WriteText("kill.json", R"({"frames": 3, "scale": 0.5, "axes": {
      "height_m": [0.5, 0.6, 0.7, 0.8, 0.9], "pitch_deg": [15, 20, 25, 30],
      "noise_scale": [0.5, 2], "method": ["a3", "plane"]}})");
  const std::string db = Path("kill.sqlite");
  ASSERT_EQ(std::system((std::string(FLOORBENCH_BIN) + " sweep " + spec + " >/dev/null 2>&1 & " +
                         "echo $! > " + Path("pid"))
                            .c_str()),
            0);
  // Kill it as soon as the first rendering is committed.
  for (int i = 0; i < 400 && (!fs::exists(db) || Counts(db)[2] == 0); ++i) {
    std::system("sleep 0.05");
  }
  std::system(("kill -9 $(cat " + Path("pid") + ") 2>/dev/null; sleep 0.2").c_str());
  const auto partial = Counts(db);
  EXPECT_GT(partial[2], 0);
  EXPECT_LT(partial[2], 80) << "the sweep finished before it could be killed";
  EXPECT_EQ(partial[0], partial[1]);
  EXPECT_EQ(partial[0], partial[2] * 3);  // whole cells only: 3 frames each
  ASSERT_EQ(Floorbench("sweep " + spec).code, 0);
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{240, 240, 80}));
}

TEST_F(SweepCliTest, A1WithoutAFloorInViewFailsItsCellsInsteadOfPretending) {
  const std::string spec = WriteText("up.json", R"({"frames": 1, "scale": 0.25,
      "axes": {"pitch_deg": [-30], "method": ["a1", "a2"]}})");
  ASSERT_EQ(Floorbench("sweep " + spec).code, 0);
  const std::string db = Path("up.sqlite");
  EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM results WHERE method = 'a1' AND status = 'ok'"), 0);
  EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM results WHERE fit_rms IS NULL"), 2);
}

TEST_F(SweepCliTest, ObstacleDensityAxisAndPlots) {
  const std::string spec = WriteText("density.json", R"({"frames": 1, "scale": 0.25,
      "axes": {"obstacles": [0, 8], "pitch_deg": [15, 25], "method": ["plane", "a1"]}})");
  ASSERT_EQ(Floorbench("sweep " + spec).code, 0);
  const std::string db = Path("density.sqlite");
  EXPECT_EQ(Counts(db)[0], 8);
  EXPECT_EQ(Scalar(db, "SELECT COUNT(DISTINCT scene) FROM results"), 2);
  for (const char* how : {"--x pitch_deg --y obstacles", "--x obstacles"}) {
    const test::Outcome plot =
        test::RunCommand("/usr/bin/python3 " + std::string(FLOORBENCH_TOOLS_DIR) + "/plot_sweep.py",
                         db + " " + how + " --out " + Path("plot.png"), dir_.string());
    EXPECT_EQ(plot.code, 0) << plot.err;
    EXPECT_TRUE(fs::exists(Path("plot.png"))) << how;
    fs::remove(Path("plot.png"));
  }
}

TEST_F(SweepCliTest, RefusesAnotherSpecAndBadSpecs) {
  ASSERT_EQ(Floorbench("sweep " + Spec("a.json") + " --max-cells 1 --db " + Path("x.sqlite")).code,
            0);
  ExpectBadInput(
      Floorbench("sweep " + Spec("b.json", R"(, "roll_deg": [5])") + " --db " + Path("x.sqlite")),
      "another spec");
  ExpectBadInput(Floorbench("sweep " + WriteText("c.json", R"({"axes": {"colour": [1]}})")),
                 "colour");
  ExpectBadInput(Floorbench("sweep " + WriteText("d.json", R"({"axes": {"method": ["a9"]}})")),
                 "a9");
  ExpectBadInput(Floorbench("sweep " + Path("none.json")), "none.json");
  ExpectBadInput(Floorbench("sweep " + WriteText("e.json", R"({"axes": {"method": []}})")),
                 "non-empty");
  ExpectBadInput(Floorbench("sweep " + WriteText("f.json", R"({"axes": {"height_m": [0.5, -1]}})")),
                 "height_m");
  EXPECT_FALSE(fs::exists(Path("f.sqlite")));  // refused before the database was made
  ExpectBadInput(Floorbench("sweep " + WriteText("g.json", R"({"frames": 2.7, "axes": {}})")),
                 "frames");
  ExpectBadInput(Floorbench("sweep " + WriteText("h.json", R"({"axes": {"method": "a2"}})")),
                 "method");
}

}  // namespace
}  // namespace floorbench
