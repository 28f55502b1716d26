"""The Studio's Make mode: export the whole fabrication package (parts, BOM, assembly sheet,
knitting files, sensor map) into a folder, as `handloom build` writes it, with progress; the
checks' problems and warnings are listed in the panel."""

from __future__ import annotations

from pathlib import Path

from handloom.studio.panel_host import PanelHost
from handloom.studio.state import Update


class MakePanel:
    def __init__(self, studio: PanelHost) -> None:
        gui = studio.server.gui
        self.studio = studio
        self.folder = gui.add_text("Folder", "build/studio")
        self.check_knitting = gui.add_checkbox("Run the knitting on the virtual machine", True)
        # the export runs outside the Studio's lock: other tabs may edit while it builds
        gui.add_button("Export fabrication package").on_click(
            studio.handler(self.export, locked=False)
        )
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.report = gui.add_markdown("")

    def export(self) -> Update:
        from handloom.make.build import build

        with self.studio.lock:  # the design as it is now
            state = self.studio.state
            design, shape, sensors = state.current.design, state.shape, state.current.sensors
        folder = Path(self.folder.value)
        self.progress.visible = True

        def tell(what: str, done: int, total: int) -> None:
            self.report.content = f"{what}: {done}/{total}"
            self.progress.value = 100.0 * done / max(total, 1)  # type: ignore[misc]

        try:
            result = build(
                design, folder, shape=shape, sensors=sensors,
                progress=tell, title=folder.name,
                check_knitting=bool(self.check_knitting.value),
            )  # fmt: skip
        finally:
            self.progress.visible = False
        lines = [f"- **check failed:** {p}" for p in result.problems]
        lines += [f"- warning: {w}" for w in result.warnings]
        verdict = "every check passed" if not result.problems else "**some checks failed**"
        self.report.content = f"{verdict} ({len(result.warnings)} warnings)\n\n" + "\n".join(lines)
        return Update(f"exported to {folder}")
