"""The paper's figures as a list: numbers, kinds, scenarios and file names, without matplotlib.

What :func:`ptsmc.figures.paper.paper_figure` draws and the files ``reproduce`` writes
(:data:`PAPER_FIGURES`, one file per format of :data:`FIGURE_FORMATS`). The list is apart from
the drawing code so that a command that only names the files (``reproduce --no-figures``, the
output checks made before any work) does not import matplotlib.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["FIGURE_FORMATS", "PAPER_FIGURES", "PaperFigure"]

#: the formats ``save_paper_figures`` writes: a 300-dpi raster and a vector file
FIGURE_FORMATS = ("png", "pdf")


@dataclass(frozen=True)
class PaperFigure:
    """One figure of the paper: what it shows and the file stem ``reproduce`` writes it under.

    Attributes
    ----------
    number : int
        The paper's figure number.
    kind : {"tracking", "noise", "schematic"}
        Which function draws it.
    scenario : str
        Scenario name of ``data/scenarios.toml`` (``""`` for the schematic).
    link : int
        1 or 2 (0 when not per link).
    stem : str
        File name without extension (``reproduce`` adds one per :data:`FIGURE_FORMATS`).
    what : str
        What it shows: the figure's title.
    """

    number: int
    kind: str
    scenario: str
    link: int
    stem: str
    what: str

    @property
    def filename(self) -> str:
        """The PNG file name (``stem + ".png"``)."""
        return f"{self.stem}.png"

    @property
    def title(self) -> str:
        """The figure title: what is shown (no figure number)."""
        return self.what

    @property
    def caption(self) -> str:
        """The caption printed under the figure: the paper's figure number and the content."""
        if self.kind == "tracking":
            return (f"Fig. {self.number} (Mary & Kara 2016): position (a), tracking error (b) and "
                    f"torque (c) of link {self.link}, {self.what.split(': ', 1)[-1]}.")
        if self.kind == "noise":
            return (f"Fig. {self.number} (Mary & Kara 2016): a noise signal; here the noise model "
                    "of data/scenarios.toml, with its statistics.")
        return (f"Fig. {self.number} (Mary & Kara 2016): schematic of the 2-DOF manipulator on the "
                "horizontal plane, drawn from Table 2.")


def _track(n, scenario, link, what):
    return PaperFigure(n, "tracking", scenario, link, f"fig{n:02d}_{scenario}_link{link}",
                       f"Link {link}: {what}")


#: Fig. number -> :class:`PaperFigure` (the mapping of the module docstring)
PAPER_FIGURES: dict[int, PaperFigure] = {
    1: PaperFigure(1, "schematic", "", 0, "fig01_schematic",
                   "2-link arm on the horizontal plane"),
    2: _track(2, "uncertainty", 1, "model uncertainty"),
    3: _track(3, "uncertainty", 2, "model uncertainty"),
    4: _track(4, "noise", 1, "feedback noise"),
    5: _track(5, "noise", 2, "feedback noise"),
    6: PaperFigure(6, "noise", "noise", 0, "fig06_noise_signal", "Feedback noise"),
    7: _track(7, "disturbance", 1, "external disturbance"),
    8: _track(8, "disturbance", 2, "external disturbance"),
}
