#!/usr/bin/env python3
"""The room check fails on a planted violation: a copy of the tree with one forbidden include, one
forbidden link, or an include cycle, is refused with the file and the edge named."""
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

SOURCE = pathlib.Path(__file__).resolve().parents[2]
CHECK = SOURCE / "tests" / "architecture" / "check_rooms.py"


class PlantedViolation(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = pathlib.Path(self.tmp.name)
        ignore = shutil.ignore_patterns("build", ".git", "*.png", "*.svg")
        for folder in ("rt", "settings", "plugins", "hal", "sim_backend", "daemon", "docs"):
            shutil.copytree(SOURCE / folder, self.root / folder, ignore=ignore)

    def tearDown(self):
        self.tmp.cleanup()

    def check(self):
        run = subprocess.run([sys.executable, str(CHECK), "--root", str(self.root)],
                             capture_output=True, text=True)
        return run.returncode, run.stdout + run.stderr

    def plant(self, file, text):
        path = self.root / file
        path.write_text(text + path.read_text())

    def test_the_copy_is_clean(self):
        code, out = self.check()
        self.assertEqual(code, 0, out)

    def test_hal_including_the_loop_is_refused(self):
        self.plant("hal/registry.cpp", '#include "core/control_loop.hpp"\n')
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("hal/registry.cpp:1: room hal/ includes core/control_loop.hpp of room "
                      "daemon/core/", out)

    def test_a_plugin_including_can_is_refused(self):
        self.plant("plugins/fam/fam.cpp", "#include <linux/can.h>\n")
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("plugins/fam/fam.cpp:1: room plugins/fam/ includes <linux/can.h> of package "
                      "linux-can", out)

    def test_the_loop_doing_io_is_refused(self):
        self.plant("daemon/core/control_loop.cpp", "#include <fstream>\n")
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("room daemon/core/ includes <fstream> of package io", out)

    def test_the_loop_including_more_of_the_hal_than_its_interface_is_refused(self):
        self.plant("daemon/core/control_loop.cpp", "#include <jointd/hal/mock_backend.hpp>\n")
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("includes jointd/hal/mock_backend.hpp of room hal/", out)

    def test_a_forbidden_link_is_refused(self):
        cmake = self.root / "hal" / "CMakeLists.txt"
        cmake.write_text(cmake.read_text() + "target_link_libraries(jointd_hal_mock PUBLIC jointd_loop)\n")
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("jointd_hal_mock (room hal/) links jointd_loop of room daemon/core/", out)

    def test_a_cycle_is_refused_even_when_each_edge_is_allowed(self):
        doc = self.root / "docs" / "architecture.md"
        doc.write_text(doc.read_text().replace("| `daemon/motion/` | `jointd_motion` | — |",
                                               "| `daemon/motion/` | `jointd_motion` | `daemon/core/` |"))
        self.plant("daemon/motion/motion.cpp", '#include "core/control_loop.hpp"\n')
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("cycle: daemon/core/ -> daemon/motion/ -> daemon/core/", out)

    def test_a_file_in_no_room_is_refused(self):
        (self.root / "stray").mkdir()
        (self.root / "stray" / "x.cpp").write_text("int x;\n")
        code, out = self.check()
        self.assertEqual(code, 1, out)
        self.assertIn("stray/x.cpp: lies in no room", out)


if __name__ == "__main__":
    unittest.main()
