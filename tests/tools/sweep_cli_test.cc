// `floorbench sweep` as a user runs it: a small grid into SQLite, resumed after a stop and after
// SIGKILL with no lost or duplicated rows, a spec change refused, and the plots drawn; its shards
// (local tasks, shards run by hand, their merge) equal one process row for row; status, and the
// Slurm submission against stand-ins for sbatch and squeue (the real cluster: sweep_slurm_test).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/testing/cli.h"
#include "tests/testing/sweep_db.h"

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
  // Finished cells over every shard file of `db`.
  static long long ShardCells(const std::string& db) {
    long long cells = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(db + ".shards", ec)) {
      if (e.path().extension() == ".sqlite") cells += Counts(e.path().string())[2];
    }
    return cells;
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
  EXPECT_GT(test::SweepScalar(db, "SELECT MIN(accuracy) FROM results WHERE method = 'plane'"), 0.9);
  EXPECT_EQ(test::SweepScalar(db, "SELECT COUNT(DISTINCT pitch_deg) FROM results"), 2);
}

TEST_F(SweepCliTest, SurvivesSigkill) {
  // Large enough to be killed mid-run: 40 renderings of 3 frames at 320x240.
  const std::string spec = WriteText("kill.json", R"({"frames": 3, "scale": 0.5, "axes": {
      "height_m": [0.5, 0.6, 0.7, 0.8, 0.9], "pitch_deg": [15, 20, 25, 30],
      "noise_scale": [0.5, 2], "method": ["a3", "plane"]}})");
  const std::string db = Path("kill.sqlite");
  ASSERT_EQ(std::system((std::string(FLOORBENCH_BIN) + " sweep " + spec + " --tasks 2 " +
                         ">/dev/null 2>&1 & echo $! > " + Path("pid"))
                            .c_str()),
            0);
  // Kill it as soon as the first rendering is committed to a shard.
  for (int i = 0; i < 400 && ShardCells(db) == 0; ++i) std::system("sleep 0.05");
  std::system(("kill -9 $(cat " + Path("pid") + ") 2>/dev/null; sleep 0.2").c_str());
  long long partial_cells = 0, partial_rows = 0;
  for (const auto& e : fs::directory_iterator(db + ".shards")) {
    // Not the hot journals: the first reader of a shard rolls its journal back and deletes it.
    if (e.path().extension() != ".sqlite") continue;
    const auto counts = Counts(e.path().string());
    EXPECT_EQ(counts[0], counts[1]) << e.path();
    EXPECT_EQ(counts[0], counts[2] * 3) << e.path();  // whole cells only: 3 frames each
    partial_cells += counts[2];
    partial_rows += counts[0];
  }
  EXPECT_GT(partial_cells, 0);
  EXPECT_LT(partial_cells, 80) << "the sweep finished before it could be killed";
  const test::Outcome status = Floorbench("sweep status " + db);
  ASSERT_EQ(status.code, 0) << status.err;
  EXPECT_NE(status.out.find(std::to_string(partial_cells) + " in shards"), std::string::npos)
      << status.out;
  ASSERT_EQ(Floorbench("sweep " + spec).code, 0);
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{240, 240, 80}));
  EXPECT_FALSE(fs::exists(db + ".shards"));  // merged, and removed by the local run
  EXPECT_EQ(partial_rows, partial_cells * 3);
}

TEST_F(SweepCliTest, A1WithoutAFloorInViewFailsItsCellsInsteadOfPretending) {
  const std::string spec = WriteText("up.json", R"({"frames": 1, "scale": 0.25,
      "axes": {"pitch_deg": [-30], "method": ["a1", "a2"]}})");
  ASSERT_EQ(Floorbench("sweep " + spec).code, 0);
  const std::string db = Path("up.sqlite");
  EXPECT_EQ(
      test::SweepScalar(db, "SELECT COUNT(*) FROM results WHERE method = 'a1' AND status = 'ok'"),
      0);
  EXPECT_EQ(test::SweepScalar(db, "SELECT COUNT(*) FROM results WHERE fit_rms IS NULL"), 2);
}

TEST_F(SweepCliTest, ObstacleDensityAxisAndPlots) {
  const std::string spec = WriteText("density.json", R"({"frames": 1, "scale": 0.25,
      "axes": {"obstacles": [0, 8], "pitch_deg": [15, 25], "method": ["plane", "a1"]}})");
  ASSERT_EQ(Floorbench("sweep " + spec).code, 0);
  const std::string db = Path("density.sqlite");
  EXPECT_EQ(Counts(db)[0], 8);
  EXPECT_EQ(test::SweepScalar(db, "SELECT COUNT(DISTINCT scene) FROM results"), 2);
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

// Every way to run the shards gives the same rows, bit for bit but for the timing: one task,
// two tasks, and three shards run by hand as Slurm tasks run them, then merged (twice).
TEST_F(SweepCliTest, ShardsLocalTasksAndMergeGiveTheSameRows) {
  const std::string spec = Spec("same.json", R"(, "roll_deg": [0, 8], "noise_scale": [1, 2])");
  for (const char* tasks : {"1", "2"}) {
    const test::Outcome run =
        Floorbench("sweep " + spec + " --tasks " + tasks + " --db " + Path(tasks) + ".sqlite");
    ASSERT_EQ(run.code, 0) << run.err;
    EXPECT_NE(run.out.find(std::string("in ") + tasks + " shards"), std::string::npos) << run.out;
    EXPECT_EQ(Counts(Path(tasks) + ".sqlite"), (std::array<long long, 3>{64, 64, 32}));
    EXPECT_FALSE(fs::exists(Path(tasks) + ".sqlite.shards"));
  }
  EXPECT_EQ(test::SweepDifferences(Path("1.sqlite"), Path("2.sqlite")), 0);

  const std::string db = Path("hand.sqlite");
  for (int shard : {0, 2}) {
    const test::Outcome run = Floorbench("sweep " + spec + " --db " + db + " --shard " +
                                         std::to_string(shard) + " --of 3");
    ASSERT_EQ(run.code, 0) << run.err;
  }
  EXPECT_FALSE(fs::exists(db));  // a shard only reads the database
  // Renderings 0, 2, 3, 5, ... of 16 (cell % 3 != 1): 11 of them, 2 settings each.
  test::Outcome status = Floorbench("sweep status " + db);
  ASSERT_EQ(status.code, 0) << status.err;
  EXPECT_NE(status.out.find("32 cells (16 renderings x 2 settings): 22 done (0 merged, 22 in "
                            "shards), 0 running, 0 pending, 0 failed, 10 missing"),
            std::string::npos)
      << status.out;
  ASSERT_EQ(Floorbench("sweep merge " + db).code, 0);
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{44, 44, 22}));
  ASSERT_EQ(Floorbench("sweep " + spec + " --db " + db + " --shard 1 --of 3").code, 0);
  // Merging twice changes nothing: the same shard files again, rows keyed by cell and frame.
  fs::copy(db + ".shards", Path("copy.shards"), fs::copy_options::recursive);
  ASSERT_EQ(Floorbench("sweep merge " + db).code, 0);
  fs::remove_all(db + ".shards");
  fs::rename(Path("copy.shards"), db + ".shards");
  const test::Outcome again = Floorbench("sweep merge " + db);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("0 new cells from 3 shards; 32 of 32 cells done"), std::string::npos)
      << again.out;
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{64, 64, 32}));
  EXPECT_EQ(test::SweepDifferences(Path("1.sqlite"), db), 0);
  // A local run of the same database merges what is left and runs nothing.
  const test::Outcome local = Floorbench("sweep " + spec + " --db " + db);
  ASSERT_EQ(local.code, 0) << local.err;
  EXPECT_NE(local.out.find("32 done, 0 to run"), std::string::npos) << local.out;
  EXPECT_EQ(test::SweepDifferences(Path("1.sqlite"), db), 0);
}

TEST_F(SweepCliTest, RefusesBadShardFlagsAndShardsOfAnotherSpec) {
  const std::string spec = Spec("s.json");
  ExpectBadInput(Floorbench("sweep " + spec + " --shard 2 --of 2"), "--shard");
  ExpectBadInput(Floorbench("sweep " + spec + " --shard 0"), "--of");
  ExpectBadInput(Floorbench("sweep " + spec + " --dry-run"), "--slurm");
  ExpectBadInput(Floorbench("sweep " + spec + " --slurm --dry-run --time 1h"), "time");
  ExpectBadInput(Floorbench("sweep status " + Path("none.sqlite")), "none.sqlite");
  EXPECT_FALSE(fs::exists(Path("s.sqlite")));
  // A shard of another spec in the folder: the merge refuses it, and merges nothing.
  ASSERT_EQ(Floorbench("sweep " + spec + " --max-cells 1").code, 0);
  const std::string other = Spec("o.json", R"(, "roll_deg": [5])");
  ASSERT_EQ(Floorbench("sweep " + other + " --db " + Path("o.sqlite") + " --shard 0 --of 4").code,
            0);
  fs::create_directories(Path("s.sqlite.shards"));
  fs::copy(Path("o.sqlite.shards/shard-0000.sqlite"), Path("s.sqlite.shards/shard-0003.sqlite"));
  ExpectBadInput(Floorbench("sweep merge " + Path("s.sqlite")), "shard-0003.sqlite");
  EXPECT_EQ(Counts(Path("s.sqlite")), (std::array<long long, 3>{4, 4, 2}));
  ExpectBadInput(Floorbench("sweep " + spec + " --db " + Path("o.sqlite") + " --shard 0 --of 4"),
                 "shard-0000.sqlite");
}

// --slurm without a cluster: --dry-run prints the scripts and writes nothing; without sbatch one
// error line; with stand-ins for sbatch and squeue (shell scripts on PATH that log their
// arguments), the submission, what status makes of the tasks' states, and the refusal to run
// the cells twice while the job runs.
TEST_F(SweepCliTest, SlurmSubmissionDryRunAndStatusAgainstStandIns) {
  const std::string spec = Spec("c.json");
  const std::string db = Path("c.sqlite");
  const test::Outcome dry = Floorbench("sweep " + spec + " --slurm --dry-run --tasks 3 --time 5");
  ASSERT_EQ(dry.code, 0) << dry.err;
  for (const char* part : {"#SBATCH --time=5", "--shard \"$SLURM_ARRAY_TASK_ID\" --of 3",
                           "sbatch --parsable --array=0-2 ", "sweep merge '" /* the merge job */,
                           "--dependency=afterany:<ARRAY_JOB_ID>"}) {
    EXPECT_NE(dry.out.find(part), std::string::npos) << part << "\n" << dry.out;
  }
  EXPECT_FALSE(fs::exists(db));
  EXPECT_FALSE(fs::exists(db + ".shards"));
  ExpectBadInput(test::RunCommand("env PATH=" + Path("nothing") + " " FLOORBENCH_BIN,
                                  "sweep " + spec + " --slurm", dir_.string()),
                 "sbatch: not found");

  fs::create_directories(Path("bin"));
  WriteText("bin/sbatch", "#!/bin/sh\necho \"$@\" >> " + Path("sbatch.log") + "\nn=$(wc -l < " +
                              Path("sbatch.log") + ")\necho $((40 + n))\n");
  WriteText("bin/squeue", "#!/bin/sh\ncat " + Path("queue") + "\n");
  WriteText("bin/sacct", "#!/bin/sh\n");  // no accounting
  for (const char* tool : {"sbatch", "squeue", "sacct"}) {
    fs::permissions(Path("bin/") + tool, fs::perms::owner_all);
  }
  const std::string with_slurm = "env PATH=" + Path("bin") + ":/usr/bin:/bin " FLOORBENCH_BIN;
  auto run = [&](const std::string& args) {
    return test::RunCommand(with_slurm, args, dir_.string());
  };
  WriteText("queue", "");
  test::Outcome submit = run("sweep " + spec + " --slurm --tasks 2 --partition debug");
  ASSERT_EQ(submit.code, 0) << submit.err;
  EXPECT_NE(submit.out.find("8 cells in 2 tasks (shards 0-1 of 2) as Slurm job 41, merge job 42"),
            std::string::npos)
      << submit.out;
  const std::string log = test::Slurp(Path("sbatch.log"));
  EXPECT_NE(log.find("--parsable --array=0-1 " + db + ".shards/sweep-array.sbatch"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("--parsable --dependency=afterany:41 " + db + ".shards/sweep-merge.sbatch"),
            std::string::npos)
      << log;
  EXPECT_NE(test::Slurp(db + ".shards/sweep-array.sbatch").find("#SBATCH --partition=debug"),
            std::string::npos);
  // Task 0 runs, task 1 waits: 2 rendering cells each.
  WriteText("queue", "41_0|RUNNING\n41_1|PENDING\n42|PENDING\n");
  test::Outcome status = run("sweep status " + db);
  EXPECT_NE(status.out.find("0 done (0 merged, 0 in shards), 4 running, 4 pending, 0 failed, "
                            "0 missing"),
            std::string::npos)
      << status.out;
  EXPECT_NE(status.out.find("0 RUNNING, 1 PENDING; merge job 42 PENDING"), std::string::npos)
      << status.out;
  ExpectBadInput(run("sweep " + spec), "Slurm job 41 still runs");
  ExpectBadInput(run("sweep " + spec + " --slurm"), "Slurm job 41 still runs");
  WriteText("queue", "41_0|COMPLETED\n41_1|COMPLETED\n42|RUNNING\n");  // the merge job runs
  ExpectBadInput(run("sweep " + spec + " --slurm"), "Slurm job 42 still runs");
  // Task 0 done (its shard, run here as the task would), task 1 cancelled: its cells failed.
  ASSERT_EQ(run("sweep " + spec + " --shard 0 --of 2").code, 0);
  WriteText("queue", "41_0|COMPLETED\n41_1|CANCELLED\n42|COMPLETED\n");
  status = run("sweep status " + db);
  EXPECT_NE(status.out.find("4 done (0 merged, 4 in shards), 0 running, 0 pending, 4 failed, "
                            "0 missing"),
            std::string::npos)
      << status.out;
  // Submitting again merges what is done and submits only the shard with missing cells.
  submit = run("sweep " + spec + " --slurm --tasks 2");
  ASSERT_EQ(submit.code, 0) << submit.err;
  EXPECT_NE(submit.out.find("4 cells in 1 tasks (shards 1 of 2) as Slurm job 43"),
            std::string::npos)
      << submit.out;
  EXPECT_EQ(Counts(db), (std::array<long long, 3>{8, 8, 4}));
}

}  // namespace
}  // namespace floorbench
