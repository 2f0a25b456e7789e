"""The Python module against the command line: the same scene run by `htmsph run` and by
`htmsph.Simulation` gives bitwise the same fields (frames at step 50 and at the end) and
monitor table, stepped with or without a per-step callback; fields are NumPy views over the
engine's memory ((n,) or, column-major, (n, k)), array() an (n, k) copy; region, material
and held masks; the run's stage, dt and residual; Ctrl-C stops a run with a checkpoint and raises KeyboardInterrupt; close(),
the context manager and a collection end a paused run with a checkpoint only when asked; a
write over held temperatures lasts one pause; bad scenes raise htmsph.SceneError; a sweep
runs from Python; the type stubs name what the module defines.

Environment: PYTHONPATH (the module), HTMSPH (the htmsph binary), SRC (the source tree),
WORK (a scratch folder). Reference: the C++ run's run.h5; tolerance: none (bitwise).
"""
import ast
import glob
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import unittest
import warnings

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
        self.assertGreater(np.max(np.abs(sim.field("u")[:, 1])), 0.0)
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

    def test_callback_every_n_steps_keeps_the_run_bitwise(self):
        sim = htmsph.Simulation(SCENE, overrides=[GRAVITY], out_dir=os.path.join(WORK, "cb"),
                                threads=2)
        seen = []

        def record(s):
            self.assertIs(s, sim)
            self.assertEqual(s.state, "paused")
            seen.append((s.steps, s.field("T").min()))

        sim.step(50, callback=record, every=20)
        self.assertEqual([k for k, _ in seen], [20, 40])
        self.assertEqual(sim.steps, 50)
        self.assert_bitwise(sim, self.frames[50])
        sim.run(callback=record, every=20)
        self.assertEqual([k for k, _ in seen], [20, 40, 60, 80, 100, 120])
        self.assertTrue(sim.finished)
        self.assert_bitwise(sim, self.frames[120])
        with self.assertRaises(ValueError):
            htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "cb0")).run(callback=record,
                                                                           every=0)

    def test_callback_false_or_an_exception_ends_the_call(self):
        sim = htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "cbx"), threads=1)
        sim.run(callback=lambda s: s.steps < 30, every=10)  # False at 30
        self.assertEqual((sim.steps, sim.state), (30, "paused"))

        def fail(s):
            if s.steps == 45:
                raise ArithmeticError("stop here")

        with self.assertRaises(ArithmeticError):
            sim.run(callback=fail, every=1)
        self.assertEqual((sim.steps, sim.state), (45, "paused"))
        sim.run()  # the run goes on from where the callback stopped it
        self.assertTrue(sim.finished)

    def test_ctrl_c_in_a_callback_stops_with_a_checkpoint(self):
        sim = htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "cbint"), threads=1)

        def interrupt(s):
            raise KeyboardInterrupt

        with self.assertRaises(KeyboardInterrupt):
            sim.run(callback=interrupt, every=25)
        self.assertEqual((sim.steps, sim.state), (25, "stopped"))
        self.assertTrue(sim.stopped)
        self.assertTrue(os.path.exists(sim.checkpoint), sim.checkpoint)

    def test_ctrl_c_stops_a_run_with_a_checkpoint(self):
        out = os.path.join(WORK, "sigint")
        child = textwrap.dedent(f"""
            import os, signal, sys, htmsph
            signal.signal(signal.SIGINT, signal.default_int_handler)
            sim = htmsph.Simulation({SCENE!r}, out_dir={out!r}, threads=1,
                                    overrides=["stage[0].steps=10000000", "output.every=100000"])
            sim.step(1)
            print("started", flush=True)
            try:
                sim.run()
            except KeyboardInterrupt:
                print("interrupted", sim.state, sim.steps, sim.checkpoint, flush=True)
                sys.exit(0)
            print("not interrupted", sim.steps, flush=True)
            sys.exit(3)
            """)
        p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, text=True)
        self.assertEqual(p.stdout.readline().strip(), "started")
        time.sleep(0.5)
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        rest, _ = p.communicate(timeout=60)
        latency = time.monotonic() - t0
        self.assertEqual(p.returncode, 0, rest)
        words = rest.split()
        self.assertEqual(words[:2], ["interrupted", "stopped"], rest)
        steps, checkpoint = int(words[2]), words[3]
        self.assertGreater(steps, 1)
        self.assertTrue(os.path.exists(checkpoint), checkpoint)
        self.assertEqual(glob.glob(os.path.join(out, "checkpoints", "*")), [checkpoint])
        with h5py.File(os.path.join(out, "run.h5"), "r") as f:  # the stop's frame
            last = max(int(g.attrs["step"]) for g in f["frames"].values())
        self.assertEqual(last, steps)
        print(f"Ctrl-C: stopped at step {steps} after {latency:.2f} s, {checkpoint}")

    def test_arrays_positions_and_components(self):
        sim = htmsph.Simulation(SCENE, overrides=[GRAVITY], out_dir=os.path.join(WORK, "arr"),
                                threads=1)
        sim.step(30)
        u = sim.array("u")
        self.assertEqual(u.shape, (200, 2))
        self.assertTrue(np.array_equal(u, sim.field("u")))
        self.assertFalse(np.shares_memory(u, sim.field("u")))  # a copy
        self.assertEqual(sim.array("sigma").shape, (200, 4))
        self.assertEqual(sim.array("T").shape, (200,))
        (T,) = sim.components("T")
        self.assertTrue(np.shares_memory(T, sim.field("T")))
        self.assertEqual(len(sim.components("sigma")), 4)
        X = sim.array("X")
        self.assertTrue(np.array_equal(sim.positions(), X + u))
        self.assertGreater(np.abs(u).max(), 0.0)
        sim.set_array("u", 2 * u)
        self.assertTrue(np.array_equal(sim.field("u")[:, 1], 2 * u[:, 1]))
        with self.assertRaises(ValueError):
            sim.set_array("u", np.zeros(200))
        with self.assertRaises(ValueError):
            sim.set_array("T", np.zeros((200, 2)))
        sim.close()

    def test_vector_fields_are_views(self):
        # (n, k) views over the engine's block storage: no copy, column-major, writable, and
        # a write is what the next step starts from (as for a scalar field).
        sim = htmsph.Simulation(SCENE, overrides=[GRAVITY], out_dir=os.path.join(WORK, "nk"),
                                threads=1)
        sim.step(10)
        for name, k in (("u", 2), ("v", 2), ("sigma", 4), ("X", 2)):
            f = sim.field(name)
            self.assertEqual(f.shape, (200, k), name)
            self.assertEqual(f.strides, (8, 8 * 200), name)
            self.assertTrue(f.flags.f_contiguous and f.flags.writeable, name)
            parts = sim.components(name)
            for c in range(k):
                self.assertTrue(np.shares_memory(f[:, c], parts[c]), name)
                self.assertEqual(f[:, c].tobytes(), parts[c].tobytes(), name)
            self.assertTrue(np.array_equal(f, sim.array(name)), name)
        # the same state written through a view and through set_array steps alike
        other = htmsph.Simulation(SCENE, overrides=[GRAVITY], out_dir=os.path.join(WORK, "nk2"),
                                  threads=1)
        other.step(10)
        v = sim.field("v")
        v[:, 1] += 1e-3
        v[:, 0] *= 0.5
        w = other.array("v")
        w[:, 1] += 1e-3
        w[:, 0] *= 0.5
        other.set_array("v", w)
        self.assertEqual(sim.field("v").tobytes(), other.field("v").tobytes())
        sim.step(5)
        other.step(5)
        self.assertEqual(sim.field("u").tobytes(), other.field("u").tobytes())
        moved = htmsph.Simulation(SCENE, overrides=[GRAVITY],
                                  out_dir=os.path.join(WORK, "nk3"), threads=1)
        moved.step(15)
        self.assertNotEqual(moved.field("u").tobytes(), sim.field("u").tobytes())
        for s in (sim, other, moved):
            s.close()

    def test_masks_and_stage(self):
        sim = htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "mask"), threads=1)
        self.assertEqual(sim.regions, ["all", "left", "right", "bottom", "top", "core"])
        self.assertEqual(sim.materials, ["rock"])
        self.assertEqual(sim.stages, ["load"])
        core = sim.region("core")
        self.assertEqual((core.dtype, core.shape), (np.dtype(bool), (200,)))
        x, y = sim.field("X").T
        inside = (x > 0.4) & (x < 0.6) & (y > 0.1) & (y < 0.4)
        self.assertTrue(np.array_equal(core, inside))
        self.assertTrue(sim.region("all").all())
        self.assertTrue(sim.material("rock").all())
        self.assertTrue(np.array_equal(sim.region("left"), x < 0.05))
        with self.assertRaises(ValueError) as e:
            sim.region("nowhere")
        self.assertIn("core", str(e.exception))
        with self.assertRaises(ValueError):
            sim.material("granite")
        self.assertEqual((sim.stage, sim.stage_index, sim.stage_step, sim.dt), ("load", 0, 0, None))
        sim.step(5)
        self.assertEqual((sim.stage, sim.stage_index, sim.stage_step), ("load", 0, 5))
        self.assertGreater(sim.dt, 0.0)
        self.assertAlmostEqual(sim.time, 5 * sim.dt, delta=1e-15)
        self.assertIsNone(sim.residual)  # no stop rule
        r = repr(sim)
        for part in ("'small block'", "200 particles", "paused at step 5", "stage 1/1 'load'"):
            self.assertIn(part, r)
        ruled = htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "rule"), threads=1,
                                  overrides=[GRAVITY, "stage[0].stop.residual=1e-30"])
        ruled.step(3)
        self.assertGreater(ruled.residual, 0.0)
        ruled.close()
        sim.close()

    def test_held_values_hold_again_at_the_next_step(self):
        sim = htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "held"), threads=1)
        left = sim.region("left")
        self.assertFalse(sim.held("T").any())  # set when the first stage begins
        sim.step(10)
        self.assertTrue(np.array_equal(sim.held("T"), left))  # 80 degC on the left side
        with self.assertRaises(ValueError):
            sim.held("p")  # no seepage
        T = sim.field("T")
        T[:] = 50.0
        self.assertTrue((T == 50.0).all())  # the write stands while paused
        sim.step(1)
        self.assertTrue((T[left] == 80.0).all())  # held again
        self.assertTrue(np.allclose(T[~left], 50.0, atol=30.0))
        self.assertTrue((T[~left] < 80.0).all())  # the free particles start from 50
        sim.close()

    def test_close_context_and_collection(self):
        def checkpoints(out):
            return glob.glob(os.path.join(out, "checkpoints", "*"))

        def frame_steps(out):
            with h5py.File(os.path.join(out, "run.h5"), "r") as f:
                return sorted(int(g.attrs["step"]) for g in f["frames"].values())

        out = os.path.join(WORK, "with")
        with htmsph.Simulation(SCENE, out_dir=out, threads=1) as sim:
            sim.step(30)
        self.assertEqual(sim.state, "stopped")
        self.assertIsNone(sim.checkpoint)
        self.assertEqual(checkpoints(out), [])
        self.assertEqual(frame_steps(out), [0, 30])  # the current state's frame
        self.assertEqual(sim.field("T").shape, (200,))  # still readable
        with self.assertRaises(htmsph.StateError):
            sim.step(1)
        sim.close()  # again: nothing

        out = os.path.join(WORK, "keep")
        sim = htmsph.Simulation(SCENE, out_dir=out, threads=1)
        sim.step(30)
        sim.close(checkpoint=True)
        self.assertEqual(checkpoints(out), [sim.checkpoint])
        self.assertIn("resume", str(self.raises_state(sim)))

        out = os.path.join(WORK, "collected")
        sim = htmsph.Simulation(SCENE, out_dir=out, threads=1)
        sim.step(30)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            del sim
        self.assertEqual([w.category for w in caught], [ResourceWarning])
        self.assertIn("step 30", str(caught[0].message))
        self.assertEqual(checkpoints(out), [])
        self.assertEqual(frame_steps(out), [0, 30])

        fresh = htmsph.Simulation(SCENE, out_dir=os.path.join(WORK, "fresh"), threads=1)
        fresh.close()  # never advanced: nothing written
        self.assertEqual(fresh.state, "closed")
        self.assertFalse(os.path.exists(os.path.join(WORK, "fresh", "run.h5")))

    def raises_state(self, sim):
        with self.assertRaises(htmsph.StateError) as e:
            sim.step(1)
        return e.exception

    def test_stubs_name_the_module(self):
        stub = os.path.join(os.path.dirname(htmsph.__file__), "htmsph.pyi")
        with open(stub) as f:
            tree = ast.parse(f.read())
        top, methods = set(), set()
        for node in tree.body:
            if isinstance(node, ast.ClassDef):
                top.add(node.name)
                if node.name == "Simulation":
                    methods = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            elif isinstance(node, ast.FunctionDef):
                top.add(node.name)
            elif isinstance(node, ast.AnnAssign):
                top.add(node.target.id)
        public = {n for n in dir(htmsph) if not n.startswith("_")} | {"__version__"}
        self.assertEqual(public - top, set())
        mine = {n for n in dir(htmsph.Simulation) if not n.startswith("_")}
        mine |= {"__init__", "__enter__", "__exit__"}
        self.assertEqual(mine - methods, set())
        self.assertEqual(methods - mine - {"__init__"}, set())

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
