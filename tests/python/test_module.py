"""The Python module against the command line: the same scene run by `htmsph run` and by
`htmsph.Simulation` gives bitwise the same fields (frames at step 50 and at the end) and
monitor table; fields are NumPy views over the engine's memory; bad scenes raise
htmsph.SceneError; a sweep runs from Python.

Environment: PYTHONPATH (the module), HTMSPH (the htmsph binary), SRC (the source tree),
WORK (a scratch folder). Reference: the C++ run's run.h5; tolerance: none (bitwise).
"""
import os
import shutil
import subprocess
import sys
import unittest

import h5py
import numpy as np

import htmsph

HTMSPH = os.environ["HTMSPH"]
SRC = os.environ["SRC"]
WORK = os.environ["WORK"]
SCENE = os.path.join(SRC, "tests", "data", "small_block.toml")
GRAVITY = "physics.gravity=[0, -9.81]"  # so that the block settles and u, sigma move


def frames_by_step(path):
    """{step: {field: array}} of a result file's frames."""
    out = {}
    with h5py.File(path, "r") as f:
        for name in f["frames"]:
            g = f["frames"][name]
            out[int(g.attrs["step"])] = {k: g[k][()] for k in g}
        monitors = {k: f["monitors"][k][()] for k in f["monitors"]}
    return out, monitors


class ModuleAgainstCommandLine(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        shutil.rmtree(WORK, ignore_errors=True)
        os.makedirs(WORK)
        cpp = os.path.join(WORK, "cpp")
        subprocess.run([HTMSPH, "run", SCENE, "--out", cpp, "--threads", "1", "--quiet",
                        "--set", GRAVITY],
                       check=True)
        cls.frames, cls.monitors = frames_by_step(os.path.join(cpp, "run.h5"))

    def assert_bitwise(self, sim, frame):
        for name in ("u", "sigma", "T"):
            mine = sim.field(name)
            mine = np.stack(mine, axis=1) if isinstance(mine, tuple) else mine
            ref = frame[name]
            self.assertEqual(mine.shape, ref.shape, name)
            self.assertTrue(np.array_equal(mine, ref), f"{name} differs at step {sim.steps}: "
                            f"max |diff| {np.max(np.abs(mine - ref))}")
            self.assertEqual(mine.tobytes(), ref.tobytes(), name)

    def test_stepped_run_equals_the_command_line_bitwise(self):
        sim = htmsph.Simulation(SCENE, overrides=[GRAVITY], out_dir=os.path.join(WORK, "py"),
                                threads=2)
        self.assertEqual(sim.particles, 200)
        self.assertLessEqual({"u", "v", "sigma", "T", "X", "volume"}, set(sim.fields))
        self.assertNotIn("p", sim.fields)  # no seepage
        sim.step(50)
        self.assertEqual(sim.steps, 50)
        self.assert_bitwise(sim, self.frames[50])
        sim.run()
        self.assertTrue(sim.finished)
        self.assertEqual(sim.steps, 120)
        self.assert_bitwise(sim, self.frames[120])
        self.assertGreater(np.max(np.abs(sim.field("u")[1])), 0.0)
        table = sim.monitor_table("centre")
        self.assertEqual(table.shape, (13, 5))
        self.assertEqual(table.tobytes(), self.monitors["centre"].tobytes())
        self.assertEqual(sim.monitors["profile"], [f"T[{k}]" for k in range(5)])
        with self.assertRaises(htmsph.StateError):
            sim.step(1)
        print(f"stepped: 200 particles, steps 50 and 120 bitwise equal to htmsph run; "
              f"final centre T {table[-1, 4]:.6f} degC")

    def test_fields_are_views_without_copy(self):
        with open(SCENE) as f:
            text = f.read()
        sim = htmsph.Simulation.from_text(text, out_dir=os.path.join(WORK, "view"), threads=1,
                                          overrides=["stage[0].steps=20"])
        T = sim.field("T")
        self.assertIs(T.base, sim)
        self.assertTrue(T.flags.writeable)
        self.assertTrue(np.shares_memory(T, sim.field("T")))
        self.assertEqual(T[0], 200.0)
        sim.step(10)
        self.assertLess(T.min(), 200.0)  # the same memory, now cooled at the left side
        T[:] = 500.0                      # written in place: the next step starts from it
        self.assertEqual(sim.field("T")[5], 500.0)
        sim.run()
        self.assertEqual(sim.steps, 20)
        self.assertGreater(T.max(), 499.0)
        del sim  # the arrays keep the simulation alive
        self.assertGreater(T.max(), 499.0)
        with self.assertRaises(ValueError):
            htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "x")).field("p")

    def test_bad_scene_raises_scene_error(self):
        with self.assertRaises(htmsph.SceneError) as e:
            htmsph.Simulation.from_text("[domain]\nwidht = 1.0\n", name="bad.toml")
        self.assertIn("bad.toml:2", str(e.exception))
        self.assertIn("widht", str(e.exception))
        self.assertIsInstance(e.exception, ValueError)
        with self.assertRaises(htmsph.SceneError) as e:
            htmsph.Simulation(SCENE, overrides=['discretisation.spacing="-1 m"'])
        self.assertIn("discretisation.spacing", str(e.exception))

    def test_sweep_from_python(self):
        sweep = os.path.join(WORK, "sweep.toml")
        with open(sweep, "w") as f:
            f.write(f'''title = "python sweep"
scene = "{SCENE}"
set = ["stage[0].steps=20"]

[[axis]]
key = "materials.rock.youngs_modulus"
values = ["3.6 GPa", "7.2 GPa"]

[[summary]]
name = "T_centre"
monitor = "centre"
column = "T"
''')
        out = os.path.join(WORK, "sweep")
        r = htmsph.run_sweep(sweep, out, jobs=2, threads=1, executable=HTMSPH)
        self.assertEqual(r["cases"], 2)
        self.assertEqual(r["done"], 2)
        self.assertEqual([c["status"] for c in r["records"]], ["done", "done"])
        self.assertTrue(os.path.exists(os.path.join(out, "sweep.csv")))
        for c in r["records"]:
            self.assertTrue(80.0 <= c["figures"]["T_centre"] <= 200.0)
        again = htmsph.run_sweep(sweep, out, jobs=2, threads=1, executable=HTMSPH)
        self.assertEqual(again["skipped"], 2)  # resumable: finished cases are kept


if __name__ == "__main__":
    result = unittest.main(exit=False, verbosity=2).result
    sys.exit(0 if result.wasSuccessful() else 1)
