"""The Studio's Grammar mode: the rules at the selected part in words, each with its options
(side, turn, branches) listed under it, and a preview of what it adds, drawn see-through in a
colour of its own; applying one; and the design graph beside the model: its selected part ringed,
a click on a part in it selects that part, and a list selects a part by name.

viser's panel HTML cannot send anything to the server, but its inline event handlers run in the
page: a click on a part of the graph writes the part's name into a text box of the panel (kept
out of sight) as typing would, and the box's update selects it."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from handloom.errors import HandloomError
from handloom.grammar.design import Step
from handloom.studio.panel_host import PanelHost, panel_svg
from handloom.studio.state import Snapshot, StudioError, Update

NO_RULE = "(select a green part)"
NO_PART = "(none)"
CHOOSE = "(choose the next rule)"
NO_OPTIONS = "(no options)"
PREVIEW_OPACITY = 0.45
PREVIEW_COLOUR = (70, 130, 235)  # blue: what a rule would make, apart from green open parts
PICK_LABEL = "Picked in the graph"  # the hidden box a click in the graph writes the part into
FINISHING = ("cap", "end", "finish", "close")  # rules that stop growth: listed after the rest
HINTS = (
    "Green parts are open: a rule grows the hand from one. *P* is the palm as a whole (at a "
    "palm part, *Rf2 at P* closes it); in the graph, *k* is how many palm cells are still free "
    "and *open* lists the symbols a rule must still replace."
)


class GrammarPanel:
    def __init__(self, studio: PanelHost) -> None:
        gui = studio.gui
        self.studio = studio
        self.steps: dict[str, Step] = {}  # "rule label · option label" → its step
        self.groups: dict[str, dict[str, Step]] = {}  # rule label → option label → step
        self.preview_handles: list[Any] = []
        self.drawn: tuple[Snapshot, Step | None] | None = None
        self.selected_text = gui.add_markdown("Nothing selected.")
        self.rule_choice = gui.add_dropdown("Rule", [NO_RULE])
        self.rule_choice.on_update(studio.handler(self._rule_chosen))
        self.option_choice = gui.add_dropdown("Options", [NO_OPTIONS])
        self.option_choice.on_update(studio.handler(self.show_preview))
        gui.add_markdown(HINTS)
        self.preview_text = gui.add_markdown("")
        gui.add_button("Apply rule").on_click(studio.handler(self.apply))
        self.part_choice = gui.add_dropdown("Part", self._part_names(), hint="select a part "
                                            "by its name in the design graph below")  # fmt: skip
        self.part_choice.on_update(studio.handler(self._part_chosen))
        self.graph_pick = gui.add_text(PICK_LABEL, "")
        self.graph_pick.on_update(studio.handler(self._graph_picked))
        self.graph = gui.add_html(self._graph_html())

    def _part_names(self) -> list[str]:
        return [NO_PART, *(n.name for n in self.studio.state.current.design.nodes.values())]

    def _part_chosen(self) -> None:
        chosen = str(self.part_choice.value)
        if chosen != NO_PART and chosen != self.studio.selected:
            self.studio.select(chosen)

    def _graph_picked(self) -> None:
        """A part clicked in the graph: select it (the box is emptied for the next click)."""
        picked = str(self.graph_pick.value).strip()
        if not picked:
            return
        self.graph_pick.value = ""  # type: ignore[misc]
        if self.studio.state.current.design.node_now(picked) is None:
            raise StudioError(f"{picked}: no such part in the design")
        self.studio.select(picked)

    def _graph_html(self) -> str:
        """The design graph, drawn as `handloom graph` draws it, at its own size; the selected
        part ringed in blue; a click on a part selects it (through the hidden pick box)."""
        from handloom.grammar.graph_svg import render_svg

        node = self.studio.selected
        box = f"label[for='{self.graph_pick._impl.uuid}']"
        css = (f".mantine-Flex-root:has(> * > * > {box}) {{ display: none; }} "
               ".handloom-graph g.node { cursor: pointer; }")  # fmt: skip
        if node:
            css += (f' .handloom-graph g.node[data-node="{node}"] circle '
                    "{ stroke: #1f5eea; stroke-width: 5; }")  # fmt: skip
        # as if typed: React hears an input event after the value is set through its setter
        click = (
            "const n = event.target.closest('g.node[data-node]'); if (!n) return; "
            f"let row = document.querySelector(`{box}`); "
            "while (row && !row.querySelector('input')) row = row.parentElement; "
            "const input = row && row.querySelector('input'); if (!input) return; "
            "Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value')"
            ".set.call(input, n.dataset.node); "
            "input.dispatchEvent(new Event('input', {bubbles: true}));"
        )
        svg = render_svg(self.studio.state.current.design)
        return panel_svg(svg, "handloom-graph", css, onclick=click)

    def selected(self, node: str | None, choose_first: bool = True) -> None:
        """List the rules at ``node`` in words; the first is previewed, or (after a rule, so
        that a second click on Apply applies nothing unchosen) none is chosen."""
        design = self.studio.state.current.design
        here = self.studio.state.rules_at(node) if node is not None else []
        self.groups = {}
        for application in here:
            step = application.step
            base, _, detail = application.description.partition(":")
            words = base if step.options() else application.description
            label = f"{step.rule} at {step.at}: {words}"
            option = ", ".join(f"{k} {v}" for k, v in step.options().items()) or NO_OPTIONS
            if detail.strip() and step.options():
                option += f" ({detail.strip()})"
            self.groups.setdefault(label, {})[option] = step
        order = sorted(self.groups, key=lambda g: g.split(": ", 1)[1].startswith(FINISHING))
        self.groups = {g: self.groups[g] for g in order}
        self.steps = {f"{g} · {o}": st for g, options in self.groups.items()
                      for o, st in options.items()}  # fmt: skip
        options = list(self.groups) or [NO_RULE if node is None else "(no rule applies here)"]
        if self.groups and not choose_first:
            options = [CHOOSE, *options]
        self.rule_choice.options = options
        if self.rule_choice.value != options[0]:
            self.rule_choice.value = options[0]  # type: ignore[misc]
        self._rule_chosen()
        names = self._part_names()
        if list(self.part_choice.options) != names:
            self.part_choice.options = names
        if self.part_choice.value != (node or NO_PART):
            self.part_choice.value = node or NO_PART  # type: ignore[misc]
        self.graph.content = self._graph_html()
        if node is None:
            self.selected_text.content = "Nothing selected."
        else:
            what = design.grammar.component_of(design.node(node).symbol).name.lower()
            self.selected_text.content = (
                f"**{node}**, a {what}: {len(self.groups)} rule(s), {len(here)} way(s) to "
                "apply them"
            )

    def _rule_chosen(self) -> None:
        """List the chosen rule's options (the first chosen) and preview it."""
        options = list(self.groups.get(str(self.rule_choice.value), {})) or [NO_OPTIONS]
        if list(self.option_choice.options) != options:
            self.option_choice.options = options
        if self.option_choice.value != options[0]:
            self.option_choice.value = options[0]  # type: ignore[misc]
        self.show_preview()

    def choose(self, step: Step) -> None:
        """Choose ``step`` in the lists (and preview it), as a designer would."""
        for group, options in self.groups.items():
            for option, candidate in options.items():
                if candidate == step:
                    self.rule_choice.value = group  # type: ignore[misc]
                    self.option_choice.value = option  # type: ignore[misc]
                    self.show_preview()
                    return
        raise StudioError(f"{step.describe()} does not apply at the selected part")

    def current_step(self) -> Step | None:
        options = self.groups.get(str(self.rule_choice.value), {})
        return options.get(str(self.option_choice.value))

    def chosen(self) -> Step:
        step = self.current_step()
        if step is None:
            raise StudioError("select a green part, then a rule that applies there")
        return step

    def show_preview(self) -> None:
        """Draw what the chosen rule would add, see-through, and say what it does, or why it
        would be refused."""
        step = self.current_step()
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
                tinted = replace(mesh, colour=PREVIEW_COLOUR)
                self.preview_handles.append(self.studio.add_mesh(name, tinted, PREVIEW_OPACITY))
        design = made.snapshot.design

        def named(n: str) -> str:
            part = design.grammar.component_of(design.node(n).symbol).name.lower()
            return f"{n}, a {part}"

        added = "; ".join(named(n) for n in made.added)
        said = [f"adds {added}"] if made.added else []
        said += [f"turns {old} into {new}" for old, new in made.relabelled]
        said += ["closes the palm"] if made.palm_closed else []
        said += [f"remakes cover {name}" for name in sorted(made.covers)]
        shown = " (drawn see-through in blue)" if self.preview_handles else ""
        notes = "".join(f"\n\n- {note}" for note in made.notes)
        self.preview_text.content = (
            f"Preview: {', '.join(said) or 'changes no part'}{shown}.{notes}"
        )

    def apply(self) -> Update:
        return self.studio.state.apply(self.chosen())

    def updated(self, update: Update) -> None:
        if update.all or (update.nodes and not update.shape):  # the derivation changed
            self.selected(self.studio.selected, choose_first=False)  # redraws the graph
        elif (update.shape or update.sensors) and self.steps:  # the preview follows, once a
            self.studio.later("preview", self.show_preview)  # drag pauses
