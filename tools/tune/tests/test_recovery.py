"""A study that survives its workers and its storage, on both storages: a worker SIGKILLed
mid-trial (its trial failed by the heartbeats and re-run), a journal lock left by a killed writer,
a torn journal record; PostgreSQL on a throwaway cluster of the test's own (pg_cluster.py); and
the errors a cluster user gets for a storage, parameter or motion config that cannot work."""
import csv
import json
import os
import re
import signal
import subprocess
import sys
import unittest

import optuna

from tests.mid_trial import hold as hold_mid_trial, release as release_held
from tests.pg_cluster import Cluster
from tests.test_tune import BASIC, FAKE, TOOL, StudyFolder

from jointd_tune import study as studies

HELD = os.path.join(os.path.dirname(FAKE), "held_jointd.py")  # FAKE, held mid-trial on request

# Six one-second trials on two workers; a worker silent for 3 s is dead.
KILLED = BASIC.replace("trials: 12", "trials: 6") + "heartbeat: {interval_s: 1, grace_s: 3}\n"


class KillAWorker:
    """The kill test, run on the storage the class names."""

    def storage(self) -> str:
        raise NotImplementedError

    def test_a_worker_killed_mid_trial_loses_no_trial(self):
        spec = self.spec(KILLED)
        url = self.storage()
        hold = os.path.join(self.dir, "hold")
        run = subprocess.Popen([sys.executable, TOOL, "run", spec.path, "--workers", "2", "--dir",
                                "out", "--storage", url, "--no-plots", "--jointd", HELD],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=self.dir, env=dict(os.environ, FAKE_JOINTD_RUN_S="1",
                                                      HELD_JOINTD=FAKE, HELD_JOINTD_HOLD=hold))
        try:
            number, worker = hold_mid_trial(spec.path, url, hold, timeout_s=120)
            pid = int(re.search(r" pid (\d+)", worker).group(1))
            os.kill(pid, signal.SIGKILL)
            release_held(hold, pid)
            out, err = run.communicate(timeout=300)
        finally:
            run.kill()
        self.assertEqual(run.returncode, 0, out + err)  # the study is complete
        self.assertIn("killed by signal 9", err)
        with open(os.path.join(self.dir, "out", "trials.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 6)
        self.assertEqual({r["state"] for r in rows}, {"COMPLETE"})
        self.assertNotIn(str(number), [r["trial"] for r in rows])  # the dead run is no row...
        again = [r for r in rows if r["retry_of"] == str(number)]
        self.assertEqual(len(again), 1)  # ...its re-run is, once, with the dead run's point
        study = studies.open_study(spec, url)
        dead = study.trials[number]
        self.assertEqual(dead.state.name, "FAIL")
        self.assertAlmostEqual(float(again[0]["fam.alpha"]), dead.params["fam.alpha"])
        self.assertEqual(len({r["fam.alpha"] for r in rows}), 6)
        status = self.tune("status", spec.path, "--dir", "out", "--storage", url)
        self.assertEqual(status.returncode, 0, status.stderr)
        self.assertIn("6 of 6 trials finished", status.stdout)
        self.assertIn(f"trial {number} ({worker}): its worker died (no heartbeat for 3 s); "
                      f"re-run as trial {again[0]['trial']} (complete)", status.stdout)
        report = self.tune("report", spec.path, "--dir", "out", "--storage", url, "--no-plots")
        self.assertEqual(report.returncode, 0, report.stderr)
        with open(os.path.join(self.dir, "out", "summary.md")) as f:
            self.assertIn(f"Workers: trial {number} ", f.read())


    def test_a_trial_whose_worker_died_before_its_first_heartbeat_is_run_again(self):
        spec = self.spec(KILLED.replace("trials: 6", "trials: 2"))
        url = self.storage()
        study = studies.open_study(spec, url)
        studies.prepare(spec, study)
        taken = study.ask()  # popped from the queue, no heartbeat yet: then the worker died
        done = self.tune("run", spec.path, "--dir", "out", "--storage", url, "--no-plots")
        self.assertEqual(done.returncode, 0, done.stderr)
        with open(os.path.join(self.dir, "out", "trials.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(sorted(r["retry_of"] for r in rows), ["", str(taken.number)])
        self.assertIn(f"trial {taken.number} (its worker unknown: it died as it took the trial): "
                      "its worker died", done.stderr)


class JournalStudy(KillAWorker, StudyFolder):
    def storage(self) -> str:
        return "journal:" + os.path.join(self.dir, "out", "journal.log")

    def test_a_lock_left_by_a_killed_writer_is_broken_after_the_grace_period(self):
        spec = self.spec(KILLED.replace("trials: 6", "trials: 2"))
        journal = os.path.join(self.dir, "out", "journal.log")
        os.makedirs(os.path.dirname(journal))
        holder = subprocess.Popen([sys.executable, "-c", (
            "import sys, time; from jointd_tune.storage import BreakableLock; "
            f"BreakableLock({journal!r}, 3).acquire(); print('held', flush=True); "
            "time.sleep(600)")],
            stdout=subprocess.PIPE, text=True, cwd=os.path.dirname(os.path.dirname(FAKE)))
        self.assertEqual(holder.stdout.readline(), "held\n")
        holder.kill()
        holder.wait()
        self.assertTrue(os.path.exists(journal + ".lock"))
        done = self.tune("run", spec.path, "--dir", "out", "--no-plots")
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertRegex(done.stderr, rf"broke {re.escape(journal)}.lock, held \d+ s by \S+ pid "
                         rf"{holder.pid} \(a worker killed while writing; the grace period is 3 s")
        self.assertIn("2 trials in", done.stdout)

    def test_a_torn_record_is_skipped_with_a_warning(self):
        spec = self.spec(KILLED)
        journal = os.path.join(self.dir, "journal.log")
        url = "journal:" + journal
        study = studies.open_study(spec, url)
        study.set_user_attr("before", 1)
        with open(journal, "rb") as f:
            last = f.read().splitlines()[-1]
        with open(journal, "ab") as f:  # a writer that died halfway through its record
            f.write(last[:len(last) // 2])
        status = self.tune("status", spec.path, "--storage", url)
        self.assertEqual(status.returncode, 0, status.stderr)
        self.assertRegex(status.stderr, r"warning: .*journal.log: a torn last record at byte \d+ "
                         r"\(\d+ bytes\) is skipped")
        # The next append closes it off, and every later reader skips it and reads on.
        studies.open_study(spec, url).set_user_attr("after", 2)
        fresh = subprocess.run([sys.executable, "-c", (
            "from jointd_tune import storage, study; from jointd_tune.spec import load; "
            f"spec = load({spec.path!r}, 'unused'); "
            f"print(sorted(study.open_study(spec, {url!r}).user_attrs.items()))")],
            capture_output=True, text=True, cwd=os.path.dirname(os.path.dirname(FAKE)))
        self.assertEqual(fresh.stdout.strip(), "[('after', 2), ('before', 1)]", fresh.stderr)
        self.assertRegex(fresh.stderr, r"a torn record at byte \d+ \(\d+ bytes, a writer died "
                         r"mid-append\) is skipped")
        with self.assertRaises(json.JSONDecodeError):  # what Optuna's own reader does with it
            optuna.storages.JournalFileStorage(journal).read_logs(0)


class PostgresStudy(KillAWorker, StudyFolder):
    @classmethod
    def setUpClass(cls):
        cls.cluster = Cluster()
        cls.addClassCleanup(cls.cluster.stop)  # whatever happens
        cls.cluster.start()
        cls.databases = 0

    def storage(self) -> str:
        PostgresStudy.databases += 1
        return self.cluster.database(f"study{self.databases}")

    def test_submit_status_and_report_share_one_server(self):
        spec = self.spec(KILLED.replace("trials: 6", "trials: 3"))
        url = self.storage()
        done = self.tune("run", spec.path, "--dir", "a", "--storage", url, "--no-plots")
        self.assertEqual(done.returncode, 0, done.stderr)
        # Another folder, the same server: the study is the server's, not the folder's.
        status = self.tune("status", spec.path, "--dir", "b", "--storage", url)
        self.assertIn("3 of 3 trials finished", status.stdout)
        report = self.tune("report", spec.path, "--dir", "b", "--storage", url, "--no-plots")
        self.assertEqual(report.returncode, 0, report.stderr)
        with open(os.path.join(self.dir, "b", "trials.csv")) as f:
            self.assertEqual(len(list(csv.DictReader(f))), 3)


class ActionableErrors(StudyFolder):
    def test_a_storage_that_cannot_be_reached_is_refused(self):
        spec = self.spec(KILLED)
        socket_dir = os.path.join(self.dir, "no-server")
        os.makedirs(socket_dir)
        for command in ("run", "status", "report", "submit"):
            done = self.tune(command, spec.path, "--storage",
                             f"postgresql://jointd@/tune?host={socket_dir}")
            self.assertEqual(done.returncode, 2, command + done.stdout + done.stderr)
            self.assertIn(f"storage postgresql://jointd@/tune?host={socket_dir}: cannot reach "
                          f"it: connection to server on socket \"{socket_dir}/.s.PGSQL.5432\" "
                          "failed", done.stderr)
            self.assertNotIn("Traceback", done.stderr)
        done = self.tune("status", spec.path, "--storage", "journal:/proc/no/journal.log")
        self.assertEqual(done.returncode, 2, done.stderr)
        self.assertIn("storage journal:/proc/no/journal.log: No such file or directory",
                      done.stderr)

    def test_a_parameter_no_plugin_declares_is_refused_with_its_line(self):
        path = self.spec(KILLED).path
        with open(path) as f:
            text = f.read().replace("fam.alpha:", "fam.alpfa:")
        with open(path, "w") as f:
            f.write(text)
        done = self.tune("run", path)
        self.assertEqual(done.returncode, 2, done.stderr)
        self.assertIn(f"{path}:4: parameters.fam.alpfa: plugin 'fam' declares no 'alpfa'",
                      done.stderr)

    def test_a_motion_config_that_does_not_load_is_refused_with_its_line(self):
        spec = self.spec(KILLED)
        with open(os.path.join(self.dir, "crouch-off.yaml"), "w") as f:
            f.write("include: base.yaml\njoint: {}\n")
        for command in ("run", "submit"):
            done = self.tune(command, spec.path)
            self.assertEqual(done.returncode, 2, done.stderr)
            self.assertIn(f"{spec.path}:6: motions.crouch.learning_off: "
                          f"{self.dir}/crouch-off.yaml does not load: fake jointd: "
                          f"{self.dir}/crouch-off.yaml: unknown key joint", done.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "studies")))  # nothing ran


if __name__ == "__main__":
    unittest.main()
