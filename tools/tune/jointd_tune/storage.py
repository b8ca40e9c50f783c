"""The study's storage, made to survive its workers: an RDB (PostgreSQL) with Optuna's heartbeats,
or Optuna's journal file with the same heartbeats, a lock that a dead writer cannot hold forever
and a torn record that is skipped instead of ending every reader.

A worker that dies mid-trial leaves its trial RUNNING. Every trial records a heartbeat every
`interval_s`; a trial whose heartbeat is older than `grace_s` is failed by the next worker that
looks (Optuna's `fail_stale_trials`) and `requeue` puts its parameters back in the queue.
"""
from __future__ import annotations

import datetime
import json
import os
import socket
import sys
import time
import uuid
import warnings
from dataclasses import dataclass
from typing import Any

import optuna
from optuna.storages import JournalFileStorage, JournalStorage
from optuna.storages._heartbeat import BaseHeartbeat
from optuna.storages._journal.file import JournalFileBaseLock
from optuna.storages._rdb import models
from optuna.storages._rdb.storage import _create_scoped_session
from optuna.trial import TrialState

from .space import SpecError

warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
MAX_RETRIES = 3  # a trial whose worker dies this often is left failed: it may be what kills them
HEARTBEAT_ATTR = "heartbeat"  # journal trials: the worker's wall clock at its last heartbeat


@dataclass
class Heartbeat:
    interval_s: int = 10  # how often a running trial says it is alive
    grace_s: int = 60     # silent this long: its worker is dead (also: a journal lock this old)


def warn(message: str) -> None:
    print(f"jointd-tune: warning: {message}", file=sys.stderr, flush=True)


def requeue(study: optuna.Study, trial: optuna.trial.FrozenTrial) -> None:
    """The failed-trial callback: the dead trial's point back in the queue, as a new trial that
    names the one it re-runs (Optuna's RetryFailedTrialCallback keys), without the dead run's
    partial results."""
    history = list(trial.system_attrs.get("retry_history", [])) + [trial.number]
    if len(history) > MAX_RETRIES:
        warn(f"trial {trial.number}'s worker died; its point killed {len(history)} workers and "
             "is not run again")
        return
    study.add_trial(optuna.trial.create_trial(
        state=TrialState.WAITING, params=trial.params, distributions=trial.distributions,
        system_attrs={"fixed_params": trial.system_attrs.get("fixed_params", {}),
                      "failed_trial": history[0], "retry_history": history}))


def retry_of(trial: optuna.trial.FrozenTrial) -> int | None:
    """The trial whose dead run this one repeats (the last of its retry history)."""
    history = trial.system_attrs.get("retry_history")
    return history[-1] if history else None


class BreakableLock(JournalFileBaseLock):
    """Optuna's open(2) O_EXCL lock file (NFSv3 and later), which a writer killed while holding
    it would hold forever: a lock file older than the grace period is broken. A write holds the
    lock for one append and fsync, milliseconds, so a lock that old has no living holder."""

    def __init__(self, journal_path: str, grace_s: float) -> None:
        self.path = journal_path + ".lock"
        self._grace_s = grace_s

    def acquire(self) -> bool:
        sleep_s = 0.001
        holder = f"{socket.gethostname()} pid {os.getpid()}\n".encode()
        while True:
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                self._break_if_stale()
                time.sleep(sleep_s)
                sleep_s = min(sleep_s * 2, 0.5)
                continue
            try:
                os.write(fd, holder)
            finally:
                os.close(fd)
            return True

    def _break_if_stale(self) -> None:
        try:
            before = os.stat(self.path)
            with open(self.path) as f:
                holder = f.read().strip() or "an unknown writer"
        except FileNotFoundError:
            return
        age = time.time() - before.st_mtime
        if age <= self._grace_s:
            return
        # Renamed away first, so that of two workers breaking it at once only one does.
        stale = f"{self.path}.{uuid.uuid4()}.stale"
        try:
            os.rename(self.path, stale)
        except FileNotFoundError:
            return
        if os.stat(stale).st_ino != before.st_ino:  # a fresh lock taken meanwhile: give it back
            try:
                os.link(stale, self.path)
            except FileExistsError:
                pass
            os.unlink(stale)
            return
        os.unlink(stale)
        warn(f"broke {self.path}, held {age:.0f} s by {holder} (a worker killed while "
             f"writing; the grace period is {self._grace_s:g} s)")

    def release(self) -> None:
        released = f"{self.path}.{uuid.uuid4()}.released"
        try:
            os.rename(self.path, released)
            os.unlink(released)
        except OSError:
            raise RuntimeError(f"{self.path}: not held by this writer (broken as stale?)")


class TolerantJournalFile(JournalFileStorage):
    """Optuna's journal file, whose reader raises on any record it cannot decode but the last,
    so one torn record (a writer that died mid-append, a lost NFS write) ends every worker and
    every `status` for good. Here a torn record is skipped with a warning: the next append closes
    it off with a newline (otherwise the next record would be glued to it), and readers skip a
    line that does not decode. A last line without its newline is an append in progress, not yet
    read."""

    def __init__(self, path: str, lock: BreakableLock) -> None:
        super().__init__(path, lock)
        self._warned: set[int] = set()

    def _warn_once(self, offset: int, message: str) -> None:
        if offset not in self._warned:
            self._warned.add(offset)
            warn(f"{self._file_path}: {message}")

    def read_logs(self, log_number_from: int) -> list[dict[str, Any]]:
        # _log_number_offset[n]: where the search for record n (counting decoded records) starts.
        start = log_number_from if log_number_from in self._log_number_offset else 0
        number, offset = start, self._log_number_offset[start]
        logs = []
        with open(self._file_path, "rb") as f:
            f.seek(offset)
            for line in f:
                if not line.endswith(b"\n"):
                    # Torn, unless an append is under way (its lock is held or it just ended).
                    if not os.path.exists(self._lock.path) and \
                            os.path.getsize(self._file_path) == offset + len(line):
                        self._warn_once(offset, f"a torn last record at byte {offset} "
                                        f"({len(line)} bytes) is skipped")
                    break
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    self._warn_once(offset, f"a torn record at byte {offset} ({len(line) - 1} "
                                    "bytes, a writer died mid-append) is skipped")
                    offset += len(line)
                    self._log_number_offset[number] = offset
                    continue
                offset += len(line)
                if number >= log_number_from:
                    logs.append(record)
                number += 1
                self._log_number_offset[number] = offset
        return logs

    def append_logs(self, logs: list[dict[str, Any]]) -> None:
        text = "".join(json.dumps(log) + "\n" for log in logs).encode("utf-8")
        self._lock.acquire()
        try:
            with open(self._file_path, "a+b") as f:
                size = f.seek(0, os.SEEK_END)
                if size and os.pread(f.fileno(), 1, size - 1) != b"\n":
                    self._warn_once(size, "closing off a torn last record (a writer died "
                                    "mid-append)")
                    text = b"\n" + text
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
        finally:
            self._lock.release()


def started_long_ago(trial: optuna.trial.FrozenTrial, grace_s: float) -> bool:
    """A RUNNING trial that never beat: its worker died between popping it and its first
    heartbeat (Optuna's ask samples in between). Optuna counts such a trial alive forever; it
    is dead once it started longer ago than the grace period (by the popping worker's clock)."""
    return (datetime.datetime.now() - trial.datetime_start).total_seconds() > grace_s


class HeartbeatRDBStorage(optuna.storages.RDBStorage):
    """Optuna's RDB storage with its heartbeats, and dead also a trial that never beat."""

    def _get_stale_trial_ids(self, study_id: int) -> list[int]:
        stale = super()._get_stale_trial_ids(study_id)
        running = {t._trial_id: t for t in self.get_all_trials(
            study_id, deepcopy=False, states=(TrialState.RUNNING,))}
        with _create_scoped_session(self.scoped_session) as session:
            beating = {row[0] for row in session.query(models.TrialHeartbeatModel.trial_id)
                       .filter(models.TrialHeartbeatModel.trial_id.in_(list(running)))}
        return stale + [i for i, t in running.items() if i not in beating and i not in stale
                        and started_long_ago(t, self.grace_period)]


class HeartbeatJournalStorage(JournalStorage, BaseHeartbeat):
    """Optuna's JournalStorage with the heartbeats Optuna 3.1 gives only its RDB storage: a
    trial's heartbeat is a system attribute holding the worker's clock (the cluster's clocks
    must agree to well within the grace period, as NTP keeps them)."""

    def __init__(self, backend: TolerantJournalFile, heartbeat: Heartbeat) -> None:
        super().__init__(backend)
        self._heartbeat = heartbeat

    def record_heartbeat(self, trial_id: int) -> None:
        self.set_trial_system_attr(trial_id, HEARTBEAT_ATTR, time.time())

    def _get_stale_trial_ids(self, study_id: int) -> list[int]:
        now, grace_s = time.time(), self._heartbeat.grace_s
        return [t._trial_id for t in self.get_all_trials(study_id, deepcopy=False,
                                                         states=(TrialState.RUNNING,))
                if (now - t.system_attrs[HEARTBEAT_ATTR] > grace_s
                    if HEARTBEAT_ATTR in t.system_attrs else started_long_ago(t, grace_s))]

    def get_heartbeat_interval(self) -> int | None:
        return self._heartbeat.interval_s

    def get_failed_trial_callback(self):
        return requeue


def open_storage(url: str, heartbeat: Heartbeat):
    """journal:PATH (a shared filesystem, NFS included) or an RDB URL (postgresql://...,
    sqlite:///...). Refuses a storage it cannot reach, saying why."""
    if url.startswith("journal:"):
        path = os.path.abspath(url[len("journal:"):])
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            backend = TolerantJournalFile(path, BreakableLock(path, heartbeat.grace_s))
        except OSError as e:
            raise SpecError(f"storage {url}: {e.strerror} ({e.filename or path})") from None
        return HeartbeatJournalStorage(backend, heartbeat)
    import sqlalchemy.exc
    try:
        return HeartbeatRDBStorage(
            url, engine_kwargs={"pool_pre_ping": True},
            heartbeat_interval=heartbeat.interval_s, grace_period=heartbeat.grace_s,
            failed_trial_callback=requeue)
    except ImportError as e:
        raise SpecError(f"storage {url}: no database driver ({e.__cause__ or e}); for "
                        "postgresql:// install python3-psycopg2") from None
    except sqlalchemy.exc.ArgumentError as e:
        raise SpecError(f"storage {url}: not a journal:PATH or database URL ({e})") from None
    except sqlalchemy.exc.OperationalError as e:
        reason = " ".join(str(e.orig or e).split())
        raise SpecError(f"storage {url}: cannot reach it: {reason}") from None

