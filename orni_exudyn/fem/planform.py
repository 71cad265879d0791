"""Planform outlines in the wing reference frame (x_W forward, y_W spanwise, metres).

A planform is described by its leading-edge and trailing-edge x as functions of y on
[y_min, y_max]. Families (``span`` b, ``root_chord`` c0, eta = |y|/b for a half wing,
eta = 2|y|/b for a symmetric planform):

- ``quarter_ellipse``: c(eta) = c0 sqrt(1 - eta^2)            area (half wing) = pi b c0 / 4
- ``rectangle``:       c(eta) = c0                            area = b c0
- ``triangle``:        c(eta) = c0 (1 - eta)                  area = b c0 / 2

``straight_edge = 'leading'``: x_LE = 0, x_TE = -c.  ``'trailing'``: x_TE = -c0, x_LE = x_TE + c
(a delta with its apex forward when the family is ``triangle`` and the planform symmetric).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Planform:
    family: str
    span: float
    root_chord: float
    symmetric: bool = False
    straight_edge: str = "leading"

    @classmethod
    def from_design(cls, design) -> "Planform":
        p = design.planform
        return cls(p["family"], p["span"], p["root_chord"], p["symmetric"], p["straight_edge"])

    @property
    def y_min(self) -> float:
        return -0.5 * self.span if self.symmetric else 0.0

    @property
    def y_max(self) -> float:
        return 0.5 * self.span if self.symmetric else self.span

    def eta(self, y):
        half = 0.5 * self.span if self.symmetric else self.span
        return np.clip(np.abs(np.asarray(y, float)) / half, 0.0, 1.0)

    def chord(self, y):
        e = self.eta(y)
        if self.family == "quarter_ellipse":
            return self.root_chord * np.sqrt(np.clip(1.0 - e * e, 0.0, None))
        if self.family == "rectangle":
            return self.root_chord * np.ones_like(e)
        if self.family == "triangle":
            return self.root_chord * (1.0 - e)
        raise ValueError(f"unknown planform family {self.family!r}")

    def x_le(self, y):
        c = self.chord(y)
        if self.straight_edge == "leading":
            return np.zeros_like(c)
        return -self.root_chord + c

    def x_te(self, y):
        return self.x_le(y) - self.chord(y)

    def area(self) -> float:
        """Exact area of the planform (m^2)."""
        b, c0 = self.span, self.root_chord
        k = {"quarter_ellipse": np.pi / 4.0, "rectangle": 1.0, "triangle": 0.5}[self.family]
        return k * b * c0

    def aspect_ratio(self) -> float:
        """b^2/S of the full wing (pair of half wings, or the symmetric planform itself)."""
        b_full = self.span if self.symmetric else 2.0 * self.span
        s_full = self.area() if self.symmetric else 2.0 * self.area()
        return b_full ** 2 / s_full

    def contains(self, x: float, y: float, tol: float = 0.0) -> bool:
        if y < self.y_min - tol or y > self.y_max + tol:
            return False
        yc = float(np.clip(y, self.y_min, self.y_max))
        xl, xt = float(self.x_le(yc)), float(self.x_te(yc))
        # tolerance in x grows where the outline is steep (near an elliptic tip)
        return xt - tol <= x <= xl + tol or self._dist_to_outline(x, y) <= tol

    def outline(self, n: int = 200) -> np.ndarray:
        """Closed outline polygon (LE root->tip, TE tip->root), shape (m, 2) as (x, y)."""
        y = np.linspace(self.y_min, self.y_max, n)
        le = np.column_stack([self.x_le(y), y])
        te = np.column_stack([self.x_te(y), y])[::-1]
        return np.vstack([le, te, le[:1]])

    def _dist_to_outline(self, x, y) -> float:
        poly = self.outline(400)
        a, b = poly[:-1], poly[1:]
        ab = b - a
        t = np.clip(((np.array([x, y]) - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-30),
                    0, 1)
        d = a + t[:, None] * ab - np.array([x, y])
        return float(np.sqrt((d * d).sum(1)).min())
