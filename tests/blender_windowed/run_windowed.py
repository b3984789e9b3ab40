"""What only a windowed Blender shows: the operators run as modal jobs (the engine on a worker thread, the
window's event loop free), Esc cancels them, and undo removes what they made. Run by ./dev.sh test:

    xvfb-run -a blender --factory-startup --enable-event-simulate --python tests/blender_windowed/run_windowed.py [-- NAME ...]

Blender 3.4's event loop drives the tests: each test is a generator run from a persistent timer, yielding
the seconds to wait (so modal operators, timers and simulated events run in between). Operators are
invoked as a button or F3 would ('INVOKE_DEFAULT', in the 3D view's context). Undo and redo are driven by
event simulation (Ctrl+Z, Ctrl+Shift+Z: `--enable-event-simulate`, Blender's own keymap runs ed.undo); the
undo step they go back over is the one the operator pushes itself when its modal job finishes; each test
pushes one step of its own only after building its input models (the step the UI would push when they
were added). The exit code is the number of failed tests.
"""
from __future__ import annotations

import os
import sys
import time
import traceback

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "blender"))

import helpers  # noqa: E402  (enables the add-on)
from shapeblend import jobs, samples, shape_keys  # noqa: E402

TIMEOUT = 120.0  # seconds any job may take here (a fresh, shared 2-core machine)


class Failure(AssertionError):
    pass


def check(condition, message: str):
    if not condition:
        raise Failure(message)


# ---- the window ---------------------------------------------------------------------------

def view3d():
    """(window, area, region) of the first 3D view."""
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return window, area, region


def invoke(operator, **properties):
    """Calls `operator` as a button in the 3D view does (invoke, with a window)."""
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        return operator('INVOKE_DEFAULT', **properties)


def push_undo(message: str):
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo_push(message=message)


def press(key: str, **modifiers):
    """A key press and release in the middle of the 3D view (event simulation)."""
    window, area, _region = view3d()
    x, y = area.x + area.width // 2, area.y + area.height // 2
    window.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    window.event_simulate(type=key, value='PRESS', x=x, y=y, **modifiers)
    window.event_simulate(type=key, value='RELEASE', x=x, y=y, **modifiers)


def wait_until(condition, what: str, timeout: float = TIMEOUT):
    start = time.perf_counter()
    while not condition():
        check(time.perf_counter() - start < timeout, f"timed out after {timeout:.0f} s waiting for {what}")
        yield 0.05


def fresh_scene():
    """An empty factory scene with the add-on enabled, once the window has settled (after loading, Blender
    redraws and compiles shaders for a while: with software OpenGL its loop is slow until then)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    yield 0.2
    helpers.enable_addon()
    yield from settle()


def settle(timeout: float = 30.0):
    """Waits until the window's loop calls this timer back within 0.1 s three times in a row."""
    start = last = time.perf_counter()
    quick = 0
    while quick < 3 and time.perf_counter() - start < timeout:
        yield 0.02
        now = time.perf_counter()
        quick = quick + 1 if now - last < 0.1 else 0
        last = now


# ---- inputs ---------------------------------------------------------------------------------

def fleet(sample, copies: int, name: str, x: float = 0.0):
    """`copies` of a sample mesh in rows, one object (the parts: its loose pieces)."""
    import numpy as np
    n = len(sample.vertices)
    grid = np.array([(60.0 * (c % 8) + x, 60.0 * (c // 8), 0.0) for c in range(copies)])
    vertices = (sample.vertices[None] + grid[:, None]).reshape(-1, 3)
    indices = (sample.face_indices[None] + n * np.arange(copies)[:, None]).ravel()
    offsets = np.concatenate([[0], np.cumsum(np.tile(np.diff(sample.face_offsets), copies))])
    return helpers.add_object(name, helpers.mesh_io.new_mesh(name, vertices, indices, offsets))


def small_models(method: str):
    """(source, target, operator properties): a pair the method finishes quickly."""
    if method == 'RECOMBINE':
        helpers.add_sample(samples.table(legs=4), "A")
        helpers.add_sample(samples.table(legs=6, top_size=(1.8, 0.05, 0.8), height=0.9), "B", location=(3, 0, 0))
    elif method in {'SPHERICAL', 'SMOOTH'}:
        helpers.add_sample(samples.box(subdivisions=3), "A")
        helpers.add_sample(samples.uv_sphere(radius=0.8, segments=16, rings=8), "B", location=(3, 0, 0))
    else:
        helpers.add_sample(samples.table(legs=4), "A")
        helpers.add_sample(samples.table(legs=3, top_size=(1.0, 0.06, 1.0)), "B", location=(3, 0, 0))
    return dict(source="A", target="B", method=method, key_count=4)


def long_models(method: str):
    """A pair on which the method's engine call runs for seconds here (Esc lands while it works)."""
    if method in {'SPHERICAL', 'SMOOTH'}:
        # (the spherical blend is the faster one: on a quiet machine 25 k + 38 k vertices were done before Esc
        # reached it, so it gets about 2.5 times as many)
        large = method == 'SPHERICAL'
        helpers.add_sample(samples.blob(segments=320 if large else 80, rings=200 if large else 50), "A")
        helpers.add_sample(samples.box(size=(1.6, 1.2, 1.4), subdivisions=128 if large else 24), "B", location=(4, 0, 0))
    else:
        light, airliner = samples.plane_pair()
        fleet(airliner, 48, "A")
        fleet(light, 60, "B", x=1000.0)
    return dict(source="A", target="B", method=method, key_count=4)


# ---- the tests --------------------------------------------------------------------------------

METHODS = ('VERTEX_BLEND', 'SPHERICAL', 'RECOMBINE', 'SMOOTH')


def modal_morph_and_undo(method: str):
    """The operator runs as a modal job and finishes with its result; Ctrl+Z (event simulation) removes
    it — the undo step is the one the operator pushed itself — and Ctrl+Shift+Z brings it back; the models
    are untouched throughout."""
    yield from fresh_scene()
    properties = small_models(method)
    push_undo("models")
    before = {name: helpers.snapshot(bpy.data.objects[name]) for name in ("A", "B")}
    check(invoke(bpy.ops.shapeblend.morph, **properties) == {'RUNNING_MODAL'}, "the operator did not go modal")
    yield from wait_until(lambda: not jobs.busy() and "A_to_B" in bpy.data.objects, "the result")
    yield 0.2
    ob = bpy.data.objects["A_to_B"]
    check(len(shape_keys.baked_key_blocks(ob)) == 4, f"{len(shape_keys.baked_key_blocks(ob))} keys, expected 4")
    for name, state in before.items():
        check(helpers.snapshot(bpy.data.objects[name]) == state, f"the model {name} changed")
    press('Z', ctrl=True)
    yield from wait_until(lambda: "A_to_B" not in bpy.data.objects, "Ctrl+Z to remove the result", 10)
    for name, state in before.items():
        check(name in bpy.data.objects and helpers.snapshot(bpy.data.objects[name]) == state,
              f"after undo the model {name} is not as it was")
    press('Z', ctrl=True, shift=True)
    yield from wait_until(lambda: "A_to_B" in bpy.data.objects, "Ctrl+Shift+Z to bring the result back", 10)


def esc_cancels_and_leaves_nothing(method: str):
    """Esc during the engine call: the operator ends at once with nothing made (no object, no mesh, no
    cache entry), the models untouched; the engine stops at its next progress report (its callback
    answered False: CancelledError on the worker thread). Before Esc, the test's own timer is called back
    while the engine works: the window's event loop goes on (how long one turn takes depends on the machine
    and is printed)."""
    yield from fresh_scene()
    properties = long_models(method)
    push_undo("models")
    before = {name: helpers.snapshot(bpy.data.objects[name]) for name in ("A", "B")}
    data = helpers.all_ids()
    yield from settle()
    operator = bpy.ops.shapeblend.morph if method != 'ANALYZE' else bpy.ops.shapeblend.analyze
    if method == 'ANALYZE':
        helpers.select(bpy.data.objects["A"], bpy.data.objects["B"])
        properties = {"sample_spacing": 0.25}  # (about 16 times the samples: seconds of sampling and contacts)
    start = time.perf_counter()
    check(invoke(operator, **properties) == {'RUNNING_MODAL'}, "the operator did not go modal")
    job = jobs.last_job()
    check(job is not None and not job.done, "the engine is not running in the background")
    running = time.perf_counter()
    yield 0.02  # one turn of the window's loop: this test's timer is called back while the engine works
    paused = time.perf_counter() - running
    check(not job.done, f"the job ended after {paused:.1f} s ({job.error!r}) before Esc could be pressed; the "
                        "input is too small to test Esc")
    print(f"  {method}: read {running - start:.2f} s; the window's loop went on while the engine ran (one turn "
          f"{paused * 1000:.0f} ms; engine at {100 * job.fraction:.0f} %, '{job.stage}')")
    press('ESC')
    yield from wait_until(lambda: not jobs.busy(), "the worker thread to stop")
    check(job.cancelled and type(job.error).__name__ == "CancelledError",
          f"the engine was not cancelled through its progress callback (error: {job.error!r})")
    yield 0.2
    check(helpers.all_ids() == data, "something was left behind: "
          + str({k: sorted(set(v) ^ set(data[k])) for k, v in helpers.all_ids().items() if v != data[k]}))
    for name, state in before.items():
        check(helpers.snapshot(bpy.data.objects[name]) == state, f"the model {name} changed")


def modal_analysis_and_undo():
    """Analyze runs as a modal job; Ctrl+Z removes its previews and its cache entry (the operator's own
    undo step), the model untouched."""
    yield from fresh_scene()
    helpers.add_sample(samples.table(legs=4), "A")
    helpers.select(bpy.data.objects["A"])
    push_undo("model")
    before = helpers.snapshot(bpy.data.objects["A"])
    data = helpers.all_ids()
    check(invoke(bpy.ops.shapeblend.analyze) == {'RUNNING_MODAL'}, "Analyze did not go modal")
    yield from wait_until(lambda: not jobs.busy() and "A_analysis" in bpy.data.objects, "the preview")
    check(any(t.startswith(".shapeblend_analysis.") for t in bpy.data.texts.keys()), "no cache entry")
    yield 0.2
    press('Z', ctrl=True)
    yield from wait_until(lambda: "A_analysis" not in bpy.data.objects, "Ctrl+Z to remove the preview", 10)
    check(helpers.all_ids() == data, "undo left something behind")
    check(helpers.snapshot(bpy.data.objects["A"]) == before, "the model changed")


TESTS = [(f"modal {m.lower()} and undo", lambda m=m: modal_morph_and_undo(m)) for m in METHODS]
TESTS += [("modal analysis and undo", modal_analysis_and_undo)]
TESTS += [(f"esc cancels {m.lower()}", lambda m=m: esc_cancels_and_leaves_nothing(m)) for m in METHODS + ('ANALYZE',)]


# ---- the runner ---------------------------------------------------------------------------------

def main():
    wanted = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    tests = [(name, test) for name, test in TESTS if not wanted or any(w in name for w in wanted)]
    results = []
    state = {"index": -1, "generator": None, "start": 0.0}
    print(f"windowed tests in Blender {bpy.app.version_string} (background: {bpy.app.background}): {len(tests)}")

    def finish():
        failed = [name for name, ok, _ in results if not ok]
        print(f"\n{len(results) - len(failed)} passed, {len(failed)} failed" + (f": {failed}" if failed else ""))
        sys.stdout.flush()
        os._exit(len(failed))

    def tick():
        if state["generator"] is None:
            state["index"] += 1
            if state["index"] >= len(tests):
                finish()
            name, test = tests[state["index"]]
            state["generator"], state["start"] = test(), time.perf_counter()
        name = tests[state["index"]][0]
        try:
            return next(state["generator"])
        except StopIteration:
            results.append((name, True, ""))
            print(f"PASSED {name} ({time.perf_counter() - state['start']:.1f} s)")
        except Exception:
            results.append((name, False, traceback.format_exc()))
            print(f"FAILED {name}\n{traceback.format_exc()}")
        state["generator"] = None
        sys.stdout.flush()
        return 0.01

    bpy.app.timers.register(tick, first_interval=0.5, persistent=True)


main()
