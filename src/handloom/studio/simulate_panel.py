"""The Studio's Simulate mode: run the design in simulation in the page.

Pick a task and Run: the trial runs on a thread of its own (the task stage's trial runner,
followed frame by frame; the Studio's lock is never held while it steps) while the hand plays
in the 3D view at real time, its sensing points coloured by pressure, each finger's p_max
plotted against the threshold, then the verdict and why. Play, pause, step and the frame
slider replay it. Free play holds the hand palm up: a slider per motor sets its goal and a ball
is placed with its handle. Open Log plays a ``handloom task run --log`` file's trial on the
hand the same way. The design's simulation model is computed once per design version.
"""

from __future__ import annotations

import shutil
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from handloom.errors import HandloomError
from handloom.studio.panel_host import PanelHost
from handloom.studio.sim_recording import Recording, load_log, log_trials
from handloom.studio.sim_runs import BALL_RADIUS, FreePlay, TrialRun, start_trial
from handloom.studio.sim_view import SimView, iter_hand_bodies
from handloom.studio.state import Snapshot, StudioError, Update
from handloom.tasks.hand_model import HandFiles, design_hand
from handloom.tasks.registry import tasks

FREE_PLAY = "free play"
SPEEDS = {"0.25×": 0.25, "0.5×": 0.5, "1×": 1.0, "2×": 2.0, "4×": 4.0}
PLAYER_TICK = 1 / 30  # s: how often the player looks for the next frame to show
PLOT_EVERY = 0.25  # s: the plot follows a playing trial this often (each update redraws it)
COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2")
# The view of a task's scene: from the front, a little above the table, along the fingers' side.
VIEW_FROM = np.array([0.8, -0.55, 0.22]) / np.linalg.norm([0.8, -0.55, 0.22])


class SimulatePanel:
    def __init__(self, host: PanelHost) -> None:
        gui = host.gui
        self.host = host
        self.hand: tuple[Snapshot, HandFiles] | None = None  # the model of one design version
        self.building = threading.Lock()
        self.starting = threading.RLock()
        self.recording: Recording | None = None
        self.view: SimView | None = None
        self.run: TrialRun | None = None
        self.play: FreePlay | None = None
        self.shown = -1  # the frame on the hand
        self.playing = False
        self.player: threading.Thread | None = None
        self.show_lock = threading.RLock()
        self.setting = False  # the slider is being moved by the player, not by a hand
        self.clicked_at = 0.0  # when Run was pressed, and when its first frame was drawn
        self.first_frame_s: float | None = None
        self.played: list[float] = []  # when each frame was shown while playing
        self.plotted_at = 0.0
        self.extra: list[Any] = []  # the free play's sliders and ball handle
        self.view_look_at = np.zeros(3)  # where the cameras were last turned to
        self.choosing = False  # the log's trials are being listed
        self.log_file: Path | None = None
        self.line = gui.add_markdown("Pick a task (or free play) and press Run.")
        self.task_choice = gui.add_dropdown("Task", (*tasks(), FREE_PLAY), initial_value="egg")
        self.seed = gui.add_number("Seed", 0, min=0, step=1)
        run = gui.add_button("Run")
        run.on_click(self._background(self.start))
        gui.add_button("Stop").on_click(lambda _: self.stop())
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.play_button = gui.add_button("Play / pause")
        self.play_button.on_click(lambda _: self.toggle())
        back, on = gui.add_button("◀ Step back"), gui.add_button("Step ▶")
        back.on_click(lambda _: self.step(-1))
        on.on_click(lambda _: self.step(1))
        self.slider = gui.add_slider("Frame", 0, 1, 1, 0)
        self.slider.on_update(self._slid)
        self.speed = gui.add_dropdown("Speed", tuple(SPEEDS), initial_value="1×")
        self.show_box = gui.add_checkbox("Show the simulation", False)
        self.show_box.on_update(lambda _: self._set_shown(self.show_box.value))
        self.states = gui.add_markdown("")
        self.verdict = gui.add_markdown("")
        self.plot_folder = gui.add_folder("Each finger's p_max")
        self.plot: Any = None
        self.motor_folder = gui.add_folder("Free play: motors and ball", expand_by_default=False)
        with gui.add_folder("Play a log", expand_by_default=False):
            self.log_path = gui.add_text("Log file", "trials.h5")
            gui.add_button("Open log").on_click(self._background(self.open_log))
            self.trial_choice = gui.add_dropdown("Trial", ("(open a log)",))
            self.trial_choice.on_update(self._background(self.load_trial))

    def updated(self, update: Update) -> None:
        """An edit of the design: the simulation shown is of the design before it, so the
        design's parts come back (Run again to simulate the new version)."""
        if (update.all or update.nodes or update.shape or update.sensors) and self.show_box.value:
            self.show_box.value = False  # type: ignore[misc]

    # -- running ------------------------------------------------------------------------------

    def _background(self, action: Any) -> Any:
        """A callback that runs ``action`` on a thread of its own (it may take seconds), its
        refusal shown in the panel's line."""

        def work() -> None:
            try:
                action()
            except HandloomError as error:
                self.line.content = f"**Refused:** {_one_line(str(error))}"
            except Exception as error:  # a thread must not fail where nobody sees it
                self.line.content = f"**Failed:** {type(error).__name__}: {_one_line(str(error))}"

        return lambda _event: threading.Thread(target=work, daemon=True).start()

    def design_hand(self) -> HandFiles:
        """The design's simulation model, computed once per design version."""
        with self.building:
            current = self.host.state.current
            if self.hand is not None and self.hand[0] is current:
                return self.hand[1]
            self.line.content = "Computing the design's simulation model (once per version)…"
            self._progress(None)
            from handloom.sim.collision import default_cache

            name = self.host.state.path.stem if self.host.state.path else "hand"
            folder = Path(tempfile.mkdtemp(prefix="handloom-studio-sim-"))
            try:
                made = design_hand(current.design, current.shape, current.sensors, name,
                                   "this design", folder, default_cache())  # fmt: skip
            finally:
                self.progress.visible = False
            if self.hand is not None:  # the last version's files: its recordings keep their models
                shutil.rmtree(self.hand[1].xml.parent.parent, ignore_errors=True)
            self.hand = (current, made)
            return made

    def start(self) -> None:
        """Run: the chosen task's trial (or free play) on the design."""
        with self.starting:  # a second Run waits for the first to be under way, then stops it
            self._start()

    def _start(self) -> None:
        self.stop()
        self.clicked_at, self.first_frame_s = time.perf_counter(), None
        hand = self.design_hand()
        if self.task_choice.value == FREE_PLAY:
            self._start_free_play(hand)
            return
        from handloom.tasks.registry import task

        chosen = task(self.task_choice.value)
        seed = int(self.seed.value)
        self.line.content = f"Running {chosen.name}, seed {seed}…"
        self._progress(0.0)
        self.run = start_trial(chosen, hand, seed, self._progress, self._trial_done)
        self._load(self.run.recording)
        self.playing = True
        self._ensure_player()

    def _trial_done(self, recording: Recording) -> None:
        """The trial has its verdict (the playing may still be behind it, or paused)."""
        self.progress.visible = False
        self._show_outcome(recording)

    def _start_free_play(self, hand: HandFiles) -> None:
        ball = hand.info.grasp_point + np.array([0.0, 0.0, BALL_RADIUS + 0.005])
        self.play = FreePlay(hand, ball)
        self._load(self.play.recording)
        self._free_play_controls(self.play)
        self.play.start()
        self.line.content = "Free play: set the motors' goals; drag the ball onto the pads."
        self.playing = True
        self._ensure_player()

    def _free_play_controls(self, play: FreePlay) -> None:
        gui = self.host.gui
        with self.motor_folder:
            for motor in play.sim.motors:
                low, high = play.ranges[motor]
                rest = float(np.clip(0.0, low, high))  # where the motor starts
                slider = gui.add_slider(motor, round(low, 3), round(high, 3), 0.01, rest)
                slider.on_update(_goal_setter(play, motor))
                self.extra.append(slider)
        ball = self.host.scene.add_transform_controls(
            "/sim_ball", scale=0.05, position=play.ball, disable_rotations=True
        )
        ball.on_update(lambda handle: setattr(play, "ball", np.array(handle.target.position)))
        self.extra.append(ball)

    def stop(self) -> None:
        """Stop the running trial or free play, and the playing (what ran stays to replay)."""
        run, play, player = self.run, self.play, self.player
        self.playing = False
        if player is not None and player is not threading.current_thread():
            player.join(timeout=5)
        if run is not None:
            run.stop.set()
            run.thread.join(timeout=5)
        if play is not None:
            play.stop.set()
            play.thread.join(timeout=5)
        for handle in self.extra:
            handle.remove()
        self.extra, self.run, self.play = [], None, None

    def _progress(self, fraction: float | None) -> None:
        """Show progress (None: under way, how far unknown)."""
        self.progress.visible = True
        self.progress.animated = fraction is None
        self.progress.value = 100.0 if fraction is None else round(100 * fraction, 1)  # type: ignore[misc]

    # -- logs ---------------------------------------------------------------------------------

    def open_log(self) -> None:
        path = self.host.confined(self.log_path.value, "log")
        if not path.is_file():
            raise StudioError(f"{path}: no such log file")
        names = log_trials(path)
        self.log_file = path
        self.choosing = True  # the trial is loaded below, not by the dropdown's own update
        try:
            self.trial_choice.options = tuple(names)
            self.trial_choice.value = names[0]  # type: ignore[misc]
        finally:
            self.choosing = False
        self.load_trial()

    def load_trial(self) -> None:
        path = self.log_file
        if path is None or self.choosing or not self.trial_choice.value.startswith("seed_"):
            return
        with self.starting:
            self._load_trial(path)

    def _load_trial(self, path: Path) -> None:
        self.stop()
        hand = self.design_hand()
        self.line.content = f"Reading {path.name} {self.trial_choice.value}…"
        recording = load_log(path, self.trial_choice.value, hand)
        self._load(recording)
        self.line.content = f"{recording.title}: {recording.count()} frames; press Play."
        self.playing = False
        self.show(0)
        self._show_outcome(recording)

    # -- playing ------------------------------------------------------------------------------

    def _load(self, recording: Recording) -> None:
        """Draw ``recording``'s model (its meshes sent once) and make its plot."""
        with self.show_lock:
            if self.view is not None:
                self.view.remove()
            self.recording, self.shown, self.played = recording, -1, []
            hand = frozenset(iter_hand_bodies(recording.model))
            tab = self.host.client
            batch = tab.atomic if tab is not None else self.host.server.atomic
            self.view = SimView(self.host.scene, recording.model, hand_bodies=hand, batch=batch)
            self.view.show(recording.model.qpos0, _mocap0(recording), None, 1.0)
            self.verdict.content = ""
            self.states.content = ""
            self._new_plot(recording)
        self.show_box.value = True  # type: ignore[misc]
        self._set_shown(True)
        self._frame_view()

    def _new_plot(self, recording: Recording) -> None:
        from viser import uplot

        if self.plot is not None:
            self.plot.remove()
        series: list[uplot.Series] = [uplot.Series(label="t (s)")]
        series += [uplot.Series(label=f, stroke=COLOURS[k % len(COLOURS)], width=2)
                   for k, f in enumerate(recording.fingers)]  # fmt: skip
        series += [uplot.Series(label=f"{name} threshold", stroke="#555555", dash=(6.0, 4.0),
                                width=1) for name in recording.thresholds]  # fmt: skip
        # the state, by its number in the machine (its own scale, on the right)
        states = ", ".join(f"{k} {name}" for k, name in enumerate(recording.state_names))
        series.append(uplot.Series(label=f"state ({states})", stroke="#333333", width=1.5,
                                   scale="state"))  # fmt: skip
        top = max(1.0, float(len(recording.state_names) - 1))
        empty = tuple(np.zeros(1) for _ in range(len(series)))
        with self.plot_folder:
            self.plot = self.host.gui.add_uplot(
                empty, tuple(series), title="p_max (raw units above the baseline)",
                scales={"x": uplot.Scale(time=False, auto=True),
                        "state": uplot.Scale(auto=False, range=(0.0, top))},
                axes=(uplot.Axis(), uplot.Axis(), uplot.Axis(scale="state", side=1, size=30)),
                aspect=1.4,
            )  # fmt: skip

    def _update_plot(self, upto: int) -> None:
        recording = self.recording
        if recording is None or self.plot is None:
            return
        times, p_max, states = recording.series(upto)
        if not len(times):
            return
        levels = [np.full(len(times), v) for v in recording.thresholds.values()]
        self.plot.data = (times, *p_max.T, *levels, states)
        self.plotted_at = time.perf_counter()

    def show(self, k: int) -> None:
        """Put frame ``k`` on the hand, the slider, the plot and the state line."""
        recording, view = self.recording, self.view
        if recording is None or view is None:
            return
        with self.show_lock:
            count = recording.count()
            if count == 0:
                return
            k = max(0, min(k, count - 1))
            frame = recording.frame(k)
            view.show(frame.qpos, frame.mocap, frame.pressure, recording.threshold)
            self.shown = k
            if self.first_frame_s is None and k > 0 and self.clicked_at:
                self.first_frame_s = time.perf_counter() - self.clicked_at
            self.setting = True
            try:
                self.slider.max = max(1, count - 1)
                self.slider.value = k  # type: ignore[misc]
            finally:
                self.setting = False
            now = time.perf_counter()
            if not self.playing or now - self.plotted_at >= PLOT_EVERY or k == count - 1:
                self._update_plot(k + 1)
            over = [
                f"**{f}** {v:.0f}" for f, v in zip(recording.fingers, frame.p_max, strict=False)
            ]
            self.states.content = (
                f"{frame.time:.2f} s · state **{frame.state}** · p_max " + ", ".join(over)
                + "\n\n" + " → ".join(f"{s} ({t:.1f} s)" for t, s in recording.transitions)
            )  # fmt: skip

    def _show_outcome(self, recording: Recording) -> None:
        if recording.verdict is None:
            return
        self.verdict.content = f"**Verdict:** {recording.verdict}"
        if recording.count() == 0:  # nothing ran (an unfit hand): the reason is the message
            self.line.content = f"**Refused:** {_one_line(recording.verdict)}"
        elif not self.line.content.startswith("**"):
            self.line.content = f"{recording.title}: {recording.count()} frames."

    def toggle(self) -> None:
        if self.recording is None:
            return
        if not self.playing and self.recording.done and self.shown >= self.recording.count() - 1:
            self.show(0)  # at the end: play from the start
        self.playing = not self.playing
        self._ensure_player()

    def step(self, by: int) -> None:
        self.playing = False
        self.show(self.shown + by)

    def _slid(self, _event: Any) -> None:
        if self.setting:
            return
        self.playing = False
        self.show(int(self.slider.value))

    def _ensure_player(self) -> None:
        if self.playing and (self.player is None or not self.player.is_alive()):
            self.player = threading.Thread(target=self._play_loop, daemon=True)
            self.player.start()

    def _play_loop(self) -> None:
        """Show the recording at the chosen speed, as fast as it is recorded at most; live
        free play shows its newest frame."""
        last_wall = time.perf_counter()
        while self.playing:
            recording = self.recording
            if recording is None:
                break
            count = recording.count()
            now = time.perf_counter()
            if self.play is not None and recording is self.play.recording:
                target = count - 1
            elif self.shown < 0:
                target = 0
            else:
                playing_to = recording.frame(self.shown).time + SPEEDS[self.speed.value] * (
                    now - last_wall
                )
                target = self.shown
                while target + 1 < count and recording.frame(target + 1).time <= playing_to:
                    target += 1
            if target != self.shown and count:
                self.show(target)
                self.played.append(now)
                last_wall = now
            if recording.done and self.shown >= recording.count() - 1:
                self.playing = False
                self.show(self.shown)  # the plot's last frame
                self._show_outcome(recording)
                break
            time.sleep(PLAYER_TICK)

    def playback_rate(self) -> float:
        """Frames shown per second over the last play (0 if fewer than two)."""
        shown = self.played
        return (len(shown) - 1) / (shown[-1] - shown[0]) if len(shown) > 1 else 0.0

    # -- the view -----------------------------------------------------------------------------

    def _set_shown(self, on: bool) -> None:
        """Show the simulation in place of the design's parts, or the design again."""
        if self.view is not None:
            self.view.handles[0].visible = on
        for handle, _version in list(self.host.parts.values()):
            handle.visible = not on

    def _frame_view(self) -> None:
        """Turn this tab's camera to the scene (the hand and what it works on); every tab's
        when no tab is behind this panel."""
        if self.view is None:
            return
        lo, hi = self.view.bounds()
        centre = (lo + hi) / 2
        distance = max(0.15, 1.1 * float(np.linalg.norm(hi - lo)))
        self.view_look_at = centre
        tab = self.host.client
        clients = [tab] if tab is not None else list(self.host.server.get_clients().values())
        for client in clients:
            with client.atomic():
                client.camera.up_direction = (0.0, 0.0, 1.0)
                client.camera.position = tuple(centre + VIEW_FROM * distance)
                client.camera.look_at = tuple(centre)


def _goal_setter(play: FreePlay, motor: str) -> Any:
    def set_goal(event: Any) -> None:
        play.goals[motor] = float(event.target.value)

    return set_goal


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _mocap0(recording: Recording) -> Any:
    model = recording.model
    import mujoco

    data = mujoco.MjData(model)
    return np.concatenate([data.mocap_pos, data.mocap_quat], axis=1)
