r"""Prescribed flapping motion (paper Eq. 2) with a smooth start (pure numpy).

    kappa(t) = kappa_mean + r(t) kappa_1 sin(2 pi phase(t)),   phase(t) = f * integral_0^t r

The amplitude AND the frequency are brought in by the same C2 ramp
r(t) = 10 s^3 - 15 s^4 + 6 s^5, s = clip(t / T_ramp, 0, 1) (quintic smoothstep), so that
kappa(0) = kappa_mean, kappa'(0) = 0 and kappa''(0) = 0: the wings start at rest relative to
the fuselage at the mean flapping angle (the note after Eq. 2). After T_ramp the motion is
exactly Eq. 2 with a constant phase offset.

Angles in rad, time in s. kappa positive = upstroke (wingtip up), see AXES.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


def smoothstep5(s: float) -> tuple[float, float, float]:
    """r, dr/ds, d2r/ds2 of the quintic smoothstep on [0, 1] (clamped outside)."""
    if s <= 0.0:
        return 0.0, 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0, 0.0
    s2 = s * s
    return (s2 * s * (10 - 15 * s + 6 * s2), 30 * s2 * (1 - s) ** 2,
            60 * s * (1 - s) * (1 - 2 * s))


def smoothstep5_integral(s: float) -> float:
    """integral_0^s r(u) du (clamped: linear continuation past s = 1)."""
    if s <= 0.0:
        return 0.0
    if s >= 1.0:
        return 0.5 + (s - 1.0)
    return s ** 4 * (2.5 - 3 * s + s * s)


@dataclass(frozen=True)
class Flapping:
    frequency_hz: float
    kappa_mean: float = math.radians(10.0)
    kappa_amplitude: float = math.radians(35.0)
    ramp_time: float = 0.25

    def phase(self, t: float) -> float:
        """Number of flapping cycles done at time t (ramped frequency)."""
        T = self.ramp_time
        if T <= 0:
            return self.frequency_hz * t
        return self.frequency_hz * T * smoothstep5_integral(t / T)

    def ramp(self, t: float) -> tuple[float, float, float]:
        T = self.ramp_time
        if T <= 0:
            return 1.0, 0.0, 0.0
        r, dr, ddr = smoothstep5(t / T)
        return r, dr / T, ddr / (T * T)

    def kappa(self, t: float) -> float:
        r, _, _ = self.ramp(t)
        return self.kappa_mean + r * self.kappa_amplitude * math.sin(2 * math.pi * self.phase(t))

    def kappa_dot(self, t: float) -> float:
        r, dr, _ = self.ramp(t)
        ph = 2 * math.pi * self.phase(t)
        w = 2 * math.pi * self.frequency_hz * r  # d(2 pi phase)/dt = 2 pi f r
        return self.kappa_amplitude * (dr * math.sin(ph) + r * w * math.cos(ph))

    def kappa_ddot(self, t: float) -> float:
        r, dr, ddr = self.ramp(t)
        ph = 2 * math.pi * self.phase(t)
        w = 2 * math.pi * self.frequency_hz * r
        dw = 2 * math.pi * self.frequency_hz * dr
        a = self.kappa_amplitude
        return a * (ddr * math.sin(ph) + 2 * dr * w * math.cos(ph)
                    + r * dw * math.cos(ph) - r * w * w * math.sin(ph))

    def cycle_start_times(self, t_end: float) -> list[float]:
        """Times at which a full flapping cycle begins (phase is an integer), up to t_end."""
        out, n = [], 0
        while True:
            # phase is monotone; invert by bisection
            lo, hi = 0.0, max(t_end, 1e-9)
            if self.phase(hi) < n:
                break
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if self.phase(mid) < n:
                    lo = mid
                else:
                    hi = mid
            out.append(hi)
            n += 1
        return out
