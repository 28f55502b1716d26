"""The Studio's Make mode: export the whole fabrication package (parts, BOM, assembly sheet,
knitting files, sensor map) and the simulation model (``sim/``) into a folder, as `handloom
build` writes them, with progress; the checks' problems and warnings are listed in the panel.

The folder is checked before anything is built (a path under a file, a folder that cannot be
written, a folder that holds other files than a package or holds the design), the package is
built whole beside it and swapped in at the end (a failed export leaves it as it was), and the
box starts at an absolute path beside the design, so it is plain where the package goes."""

from __future__ import annotations

import os
from pathlib import Path

from handloom.errors import HandloomError
from handloom.files import staged_folder
from handloom.make.package import check_package_folder
from handloom.studio.panel_host import PanelHost
from handloom.studio.state import StudioError, Update


def default_folder(design: Path | None, root: Path | None) -> Path:
    """Beside the design (``<folder>/<name>-build``), or in the root or working folder."""
    if design is not None:
        base = (root / design if root is not None else design).resolve()
        return base.with_name(f"{base.stem}-build")
    return ((root or Path.cwd()) / "studio-build").resolve()


def check_folder(folder: Path) -> None:
    """Refuse a folder that cannot be written before anything is built: it is a file, or it is
    under one, or the nearest folder that exists cannot be written."""
    if folder.exists() and not folder.is_dir():
        raise StudioError(f"{folder}: exists and is not a folder")
    for parent in folder.parents:
        if parent.exists():
            if not parent.is_dir():
                raise StudioError(f"{folder}: {parent} is a file, not a folder")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise StudioError(f"{folder}: cannot write in {parent}")
            return


class MakePanel:
    def __init__(self, studio: PanelHost) -> None:
        gui = studio.gui
        self.studio = studio
        start = default_folder(studio.state.path, studio.root)
        self.folder = gui.add_text("Folder", str(start))
        self.check_knitting = gui.add_checkbox("Run the knitting on the virtual machine", True)
        self.with_sim = gui.add_checkbox("Write the simulation model (sim/)", True)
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
            title = state.path.stem if state.path is not None else "hand"
            folder = self.studio.confined(self.folder.value, "folder")
            root = self.studio.root
            source = None if state.path is None else (root / state.path if root else state.path)
        check_folder(folder)
        try:
            check_package_folder(folder, source)
        except HandloomError as error:
            raise StudioError(str(error)) from None
        self.progress.visible = True

        def tell(what: str, done: int, total: int) -> None:
            self.report.content = f"{what}: {done}/{total}"
            self.progress.value = 100.0 * done / max(total, 1)  # type: ignore[misc]

        try:
            # Built whole beside the folder and swapped in at the end (as the CLI's build): an
            # export that fails leaves the folder as it was.
            with staged_folder(folder) as staging:
                result = build(
                    design, staging, shape=shape, sensors=sensors,
                    progress=tell, title=title,
                    check_knitting=bool(self.check_knitting.value),
                )  # fmt: skip
                if self.with_sim.value:
                    from handloom.sim.collision import default_cache
                    from handloom.sim.export import write_sim
                    from handloom.sim.from_design import build_sim_model

                    tell("simulation model", 0, 1)
                    model = build_sim_model(result, shape, sensors, title, default_cache())
                    write_sim(model, staging / "sim")
                    tell("simulation model", 1, 1)
        except OSError as error:
            self.report.content = f"**Export failed:** {error.filename or folder}: {error.strerror}"
            raise StudioError(
                f"{error.filename or folder}: cannot write: {error.strerror}"
            ) from error
        except BaseException as error:
            self.report.content = f"**Export failed:** {error}"
            raise
        finally:
            self.progress.visible = False
        lines = [f"- **check failed:** {p}" for p in result.problems]
        lines += [f"- warning: {w}" for w in result.warnings]
        verdict = "every check passed" if not result.problems else "**some checks failed**"
        self.report.content = f"{verdict} ({len(result.warnings)} warnings)\n\n" + "\n".join(lines)
        return Update(f"exported to {folder}")
