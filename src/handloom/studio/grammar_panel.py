"""The Studio's Grammar mode: the rule applications at the selected part, each with its options
(side, turn, branches) and a preview of what it adds, drawn see-through on the hand; applying
one; and the design graph beside the model."""

from __future__ import annotations

from typing import Any

from handloom.errors import HandloomError
from handloom.grammar.design import Step
from handloom.studio.panel_host import PanelHost, panel_svg
from handloom.studio.state import Snapshot, StudioError, Update

NO_RULE = "(select a green part)"
CHOOSE = "(choose the next rule)"
PREVIEW_OPACITY = 0.45


class GrammarPanel:
    def __init__(self, studio: PanelHost) -> None:
        gui = studio.server.gui
        self.studio = studio
        self.steps: dict[str, Step] = {}
        self.preview_handles: list[Any] = []
        self.drawn: tuple[Snapshot, Step | None] | None = None
        self.selected_text = gui.add_markdown("Nothing selected.")
        self.rule_choice = gui.add_dropdown("Rule", [NO_RULE])
        self.rule_choice.on_update(studio.handler(self.show_preview))
        self.preview_text = gui.add_markdown("")
        gui.add_button("Apply rule").on_click(studio.handler(self.apply))
        self.graph = gui.add_html(self._graph_html())

    def _graph_html(self) -> str:
        """The design graph, drawn as `handloom graph` draws it, scaled to the panel."""
        from handloom.grammar.graph_svg import render_svg

        return panel_svg(render_svg(self.studio.state.current.design), "handloom-graph")

    def selected(self, node: str | None, choose_first: bool = True) -> None:
        """List the rule applications at ``node``; the first is previewed, or (after a rule,
        so that a second click on Apply applies nothing unchosen) none is chosen."""
        here = self.studio.state.rules_at(node) if node is not None else []
        self.steps = {a.step.describe(): a.step for a in here}
        options = list(self.steps) or [NO_RULE if node is None else "(no rule applies here)"]
        if self.steps and not choose_first:
            options = [CHOOSE, *options]
        self.rule_choice.options = options
        if self.rule_choice.value != options[0]:
            self.rule_choice.value = options[0]  # type: ignore[misc]  # previews it
        self.show_preview()
        if node is None:
            self.selected_text.content = "Nothing selected."
        else:
            self.selected_text.content = f"{len(here)} rule application(s) at {node}"

    def chosen(self) -> Step:
        step = self.steps.get(self.rule_choice.value)
        if step is None:
            raise StudioError("select a green part, then a rule that applies there")
        return step

    def show_preview(self) -> None:
        """Draw what the chosen rule would add, see-through, and say what it does, or why it
        would be refused."""
        step = self.steps.get(self.rule_choice.value)
        drawn = self.drawn
        if drawn is not None and drawn[0] is self.studio.state.current and drawn[1] == step:
            return  # already shown (choosing an option and listing them both ask)
        self.drawn = (self.studio.state.current, step)
        for handle in self.preview_handles:
            handle.remove()
        self.preview_handles = []
        if step is None:
            self.preview_text.content = ""
            return
        try:
            made = self.studio.state.preview(step)
        except HandloomError as error:
            self.preview_text.content = f"Preview: **would be refused**: {error}"
            return
        meshes = self.studio.cache.meshes(
            made.assembly, made.shape.points, made.touched, forget=False
        )
        for mesh in meshes:  # what would be new or would change
            now = self.studio.parts.get(mesh.node)
            if now is None or now[1] != mesh.version:
                name = f"/preview/{mesh.node.replace(' ', '_')}"
                self.preview_handles.append(self.studio.add_mesh(name, mesh, PREVIEW_OPACITY))
        design = made.snapshot.design
        added = ", ".join(f"{n} ({design.node(n).symbol})" for n in made.added)
        said = [f"adds {added}"] if made.added else []
        said += [f"turns {old} into {new}" for old, new in made.relabelled]
        said += ["closes the palm"] if made.palm_closed else []
        said += [f"remakes cover {name}" for name in sorted(made.covers)]
        shown = " (drawn see-through)" if self.preview_handles else ""
        notes = "".join(f"\n\n- {note}" for note in made.notes)
        self.preview_text.content = (
            f"Preview: {', '.join(said) or 'changes no part'}{shown}.{notes}"
        )

    def apply(self) -> Update:
        return self.studio.state.apply(self.chosen())

    def updated(self, update: Update) -> None:
        if update.all or (update.nodes and not update.shape):  # the derivation changed
            self.graph.content = self._graph_html()
            self.selected(self.studio.selected, choose_first=False)
        elif (update.shape or update.sensors) and self.steps:  # the preview follows, once a
            self.studio.later("preview", self.show_preview)  # drag pauses
