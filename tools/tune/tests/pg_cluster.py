"""A throwaway PostgreSQL cluster for the tests: Debian's initdb and pg_ctl as an unprivileged
user (postgres when run as root), listening only on a Unix socket in its own temp folder, stopped
and removed afterwards.

    with Cluster() as pg: url = pg.database("study")      # in Python
    python3 pg_cluster.py start DIR  -> prints the server's URL (database postgres)
    python3 pg_cluster.py stop DIR                         # from a shell's cleanup
"""
from __future__ import annotations

import glob
import os
import pwd
import shutil
import subprocess
import sys
import tempfile

USER = "jointd"  # the cluster's superuser; trust authentication on the socket only


def _bin(name: str) -> str:
    found = sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"),
                   key=lambda p: int(p.split("/")[4]))
    if not found:
        raise RuntimeError(f"no {name} under /usr/lib/postgresql (install postgresql)")
    return found[-1]


class Cluster:
    def __init__(self, folder: str | None = None) -> None:
        self.folder = folder or tempfile.mkdtemp(prefix="jointd-pg.")
        self.data = os.path.join(self.folder, "data")
        self.log = os.path.join(self.folder, "postgres.log")
        # PostgreSQL refuses to run as root.
        self.as_user = ["runuser", "-u", "postgres", "--"] if os.geteuid() == 0 else []

    def _run(self, *command: str) -> None:
        done = subprocess.run(self.as_user + list(command), capture_output=True, text=True)
        if done.returncode != 0:
            log = open(self.log).read()[-3000:] if os.path.exists(self.log) else ""
            raise RuntimeError(f"{' '.join(command)} exited {done.returncode}: "
                               f"{done.stderr.strip()}\n--- {self.log}\n{log}")

    def start(self) -> str:
        if self.as_user:
            owner = pwd.getpwnam("postgres")
            os.chown(self.folder, owner.pw_uid, owner.pw_gid)
        os.chmod(self.folder, 0o755)  # the socket, for the tests' own user
        self._run(_bin("initdb"), "-D", self.data, "-U", USER, "--auth=trust", "-E", "UTF8",
                  "--no-sync")
        self._run(_bin("pg_ctl"), "-D", self.data, "-l", self.log, "-w", "-t", "60", "-o",
                  f"-k {self.folder} -c listen_addresses='' -F", "start")
        return self.url("postgres")

    def url(self, database: str) -> str:
        return f"postgresql://{USER}@/{database}?host={self.folder}"

    def database(self, name: str) -> str:
        """A new, empty database; its URL."""
        self._run(_bin("createdb"), "-h", self.folder, "-U", USER, name)
        return self.url(name)

    def stop(self) -> None:
        if os.path.exists(os.path.join(self.data, "postmaster.pid")):
            subprocess.run(self.as_user + [_bin("pg_ctl"), "-D", self.data, "-m", "immediate",
                                           "-w", "stop"], capture_output=True)
        shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self) -> "Cluster":
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *_) -> None:
        self.stop()


def main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[1] not in ("start", "stop"):
        print(__doc__, file=sys.stderr)
        return 2
    os.makedirs(argv[2], exist_ok=True)
    cluster = Cluster(argv[2])
    if argv[1] == "stop":
        cluster.stop()
        return 0
    try:
        print(cluster.start())
    except RuntimeError as e:
        print(f"pg_cluster: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
