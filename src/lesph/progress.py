"""Progress reporting: a tqdm bar on a terminal, plain log lines at a steady interval otherwise."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, t0: float, t_end: float, log_every: float = 10.0, enabled: bool = True,
                 stream=None):
        self.stream = stream or sys.stderr
        self.t_end = t_end
        self.enabled = enabled
        self.log_every = log_every
        self.wall0 = time.perf_counter()
        self.t0 = t0
        self.last_log = self.wall0
        self.steps = 0
        self.bar = None
        if enabled and self.stream.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=t_end, initial=t0, unit="t", file=self.stream,
                            bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} [{elapsed}<{remaining}"
                                       "{postfix}]")
        self._t = t0

    def update(self, t: float, step: int, dt: float, binding: str) -> None:
        self.steps += 1
        now = time.perf_counter()
        rate = self.steps / max(now - self.wall0, 1e-9)
        if self.bar is not None:
            self.bar.set_postfix_str(f"step {step}, {rate:.1f} steps/s, dt={dt:.3g} ({binding})",
                                     refresh=False)
            self.bar.update(t - self._t)
        elif self.enabled and now - self.last_log >= self.log_every:
            frac = (t - self.t0) / max(self.t_end - self.t0, 1e-300)
            eta = (now - self.wall0) * (1 - frac) / frac if frac > 0 else float("inf")
            print(f"t = {t:.6g} / {self.t_end:.6g}  step {step}  dt = {dt:.3g} ({binding})  "
                  f"{rate:.1f} steps/s  ETA {eta:.0f} s", file=self.stream, flush=True)
            self.last_log = now
        self._t = t

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
