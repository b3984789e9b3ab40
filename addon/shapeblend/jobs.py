"""Long engine calls without freezing Blender: an operator reads its inputs on the main thread, the
engine runs on a worker thread (it releases the GIL), and a modal timer shows the progress in the
status bar until the result is written, again on the main thread. Esc cancels: the engine's progress
callback answers False, so it stops with CancelledError at its next report, and everything the
operator made so far (the models' read copies) is removed; the user's objects are never touched.

In the background (`blender -b`, the bpy module) and from scripts (`bpy.ops.x()`, which calls
execute), the same three steps run one after the other, synchronously.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any, Callable, Optional

import bpy

from ._core import CancelledError, Error
from .compat import poll_message

#: Worker threads that have not ended yet (a cancelled engine call ends at its next progress report).
_ALIVE: list[threading.Thread] = []

#: Events a running job lets through so that the view can still be navigated; everything else (edits,
#: undo, deleting the models being read) waits until the job has ended.
NAVIGATION = {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE', 'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'TRACKPADPAN',
              'TRACKPADZOOM', 'MOUSEROTATE', 'NDOF_MOTION', 'TIMER_REPORT', 'WINDOW_DEACTIVATE'}


_LAST: list = [None]


def last_job():
    """The last job started in a window (its progress, whether it was cancelled, its error): for tests."""
    return _LAST[0]


def busy() -> bool:
    """Whether an engine call of this add-on is still running (or still stopping after Esc)."""
    _ALIVE[:] = [thread for thread in _ALIVE if thread.is_alive()]
    return bool(_ALIVE)


@dataclass
class Work:
    """What an operator prepared on the main thread.

    compute(progress) runs the engine with the prepared data only (no bpy: it runs on a worker
    thread); finish(result) writes the result (main thread) and returns the operator's status;
    release() removes what was made for the job (read copies of the models) when it ends without
    finishing. `label` names the job in the status bar."""
    label: str
    compute: Callable[[Callable[[float, str], bool]], Any]
    finish: Callable[[Any], set]
    release: Callable[[], None] = lambda: None


class _Job:
    """One engine call on a worker thread: progress recorded for the status bar, cancellation through
    the progress callback."""

    def __init__(self, work: Work):
        self.work = work
        self.fraction, self.stage = 0.0, "starting"
        self.cancelled = False
        self.result, self.error, self.done = None, None, False
        self.thread = threading.Thread(target=self._run, name=f"shapeblend: {work.label}", daemon=True)

    def progress(self, fraction: float, stage: str) -> bool:
        self.fraction, self.stage = float(fraction), str(stage)
        return not self.cancelled

    def _run(self):
        try:
            self.result = self.work.compute(self.progress)
        except BaseException as error:  # handed to the main thread
            self.error = error
        finally:
            self.done = True

    def start(self):
        _ALIVE.append(self.thread)
        self.thread.start()


class EngineOperator:
    """Mixin of the operators that call the engine: subclasses implement prepare(context) -> Work
    (raising shapeblend.Error for bad input) and bpy.types.Operator; this class provides execute
    (synchronous), invoke (modal in a window) and modal."""

    _job: Optional[_Job] = None
    _timer = None

    @classmethod
    def poll_engine(cls, context) -> bool:
        """The shared part of poll(): no other engine call running."""
        if busy():
            poll_message(cls, "Shapeblend is still working on the previous job (press Esc to cancel it)")
            return False
        return True

    def prepare(self, context) -> Work:  # pragma: no cover - implemented by every operator
        raise NotImplementedError

    def execute(self, context):
        try:
            work = self.prepare(context)
        except Error as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            result = work.compute(lambda fraction, _stage: wm.progress_update(int(100 * fraction)) or True)
        except BaseException as error:
            work.release()
            if not isinstance(error, Error):
                raise
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            wm.progress_end()
        return work.finish(result)

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            work = self.prepare(context)
        except Error as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._job = _LAST[0] = _Job(work)
        self._job.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        self._status(context)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        job = self._job
        if event.type == 'ESC' and event.value == 'PRESS' and not job.cancelled:
            job.cancelled = True  # the engine stops at its next progress report
            self._end(context)
            job.work.release()
            self.report({'WARNING'}, f"{job.work.label}: cancelled; nothing was created")
            return {'CANCELLED'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'} if event.type in NAVIGATION else {'RUNNING_MODAL'}
        if not job.done:
            self._status(context)
            return {'RUNNING_MODAL'}
        self._end(context)
        if job.error is not None:
            job.work.release()
            if isinstance(job.error, CancelledError):
                self.report({'WARNING'}, f"{job.work.label}: cancelled; nothing was created")
                return {'CANCELLED'}
            if not isinstance(job.error, Error):
                raise job.error
            self.report({'ERROR'}, str(job.error))
            return {'CANCELLED'}
        return job.work.finish(job.result)

    def _status(self, context):
        """The status bar's text, rewritten only when it changes (each change redraws the status bar)."""
        job = self._job
        text = f"Shapeblend: {job.work.label} — {job.stage}, {100 * job.fraction:.0f} % — Esc to cancel"
        if text != getattr(self, "_shown", None) and context.workspace is not None:
            context.workspace.status_text_set(text)
            self._shown = text

    def _end(self, context):
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        if context.workspace is not None:
            context.workspace.status_text_set(None)
