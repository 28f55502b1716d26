"""Random knitout programs the reference DAT back end accepts, to hold our encoder to its rules
beyond the programs handloom writes today: both beds, racking (whole and quarter pitch), drops,
a-misses, transfers and splits, several carriers at once, carriers brought in with and without
the hook, stitch and speed numbers, the presser, pauses, negative needles, and beds wider than a
255-pixel run. The knitting itself need not make sense: the back end does not simulate loops."""

from __future__ import annotations

import random

HEADER = ";!knitout-2\n;;Machine: SWG091N2\n;;Gauge: 15\n;;Carriers: 1 2 3 4 5 6 7 8 9 10\n"


class _Writer:
    def __init__(self, rng: random.Random, low: int, high: int) -> None:
        self.rng, self.low, self.high = rng, low, high
        self.lines: list[str] = []
        self.active: list[str] = []  # carriers in and already stitched
        self.hook: str | None = None  # the carrier on the inserting hook, not yet released
        self.racking = 0.0

    def needle(self) -> int:
        return self.rng.randint(self.low, self.high)

    def direction(self) -> str:
        return self.rng.choice("+-")

    def carriers(self) -> str:
        if len(self.active) >= 2 and self.rng.random() < 0.15:
            return " ".join(self.rng.sample(self.active, 2))
        return self.rng.choice(self.active)

    def bring_in(self) -> None:
        free = [str(c) for c in range(1, 11) if str(c) not in self.active]
        if not free:
            return
        carrier = self.rng.choice(free)
        with_hook = self.hook is None and self.rng.random() < 0.6
        self.lines.append(f"{'inhook' if with_hook else 'in'} {carrier}")
        op = self.rng.choice(["knit", "tuck"])
        self.lines.append(f"{op} {self.direction()} f{self.needle()} {carrier}")
        self.active.append(carrier)
        if with_hook:
            self.hook = carrier

    def release(self) -> None:
        if self.hook is not None:
            self.lines.append(f"releasehook {self.hook}")
            self.hook = None

    def take_out(self, carrier: str) -> None:
        if self.hook == carrier:
            self.release()
        elif self.hook is not None:
            self.lines.append(f"out {carrier}")  # outhook needs the hook free
            self.active.remove(carrier)
            return
        self.lines.append(f"{self.rng.choice(['out', 'outhook'])} {carrier}")
        self.active.remove(carrier)

    def stitches(self) -> None:
        """A run of stitches in one direction, as a course would make."""
        carriers, d = self.carriers(), self.direction()
        op = self.rng.choice(["knit", "knit", "tuck", "miss"])
        start, length = self.needle(), self.rng.randint(1, 40)
        step = 1 if d == "+" else -1
        for i in range(length):
            n = start + step * i * self.rng.choice([1, 1, 2])
            if not self.low <= n <= self.high:
                break
            bed = "b" if self.rng.random() < 0.2 else "f"
            self.lines.append(f"{op} {d} {bed}{n} {carriers}")

    def transfers(self) -> None:
        whole = int(self.racking)
        if whole != self.racking:
            self.rack(float(self.rng.randint(-2, 2)))
            whole = int(self.racking)
        for _ in range(self.rng.randint(1, 12)):
            front = self.needle()
            if self.rng.random() < 0.5:
                self.lines.append(f"xfer f{front} b{front - whole}")
            else:
                self.lines.append(f"xfer b{front - whole} f{front}")

    def rack(self, racking: float) -> None:
        self.racking = racking
        self.lines.append(f"rack {racking:g}")

    def step(self) -> None:
        rng = self.rng
        roll = rng.random()
        if not self.active or roll < 0.08:
            self.bring_in()
        elif roll < 0.5:
            self.stitches()
        elif roll < 0.62:
            self.transfers()
        elif roll < 0.68:
            self.rack(rng.randint(-3, 3) + rng.choice([0.0, 0.0, 0.25]))
        elif roll < 0.72:
            self.lines.append(f"drop {rng.choice('fb')}{self.needle()}")
        elif roll < 0.75:
            self.lines.append(f"amiss {rng.choice('fb')}{self.needle()}")
        elif roll < 0.78 and int(self.racking) == self.racking:
            n = self.needle()
            self.lines.append(f"split {self.direction()} f{n} b{n - int(self.racking)} "
                              f"{self.carriers()}")  # fmt: skip
        elif roll < 0.84:
            self.release()
        elif roll < 0.88:
            self.take_out(rng.choice(self.active))
        elif roll < 0.91:
            self.lines.append(f"x-stitch-number {rng.choice([0, 5, 7, 42, 300])}")
        elif roll < 0.93:
            self.lines.append(f"x-speed-number {rng.choice([0, 3, 15])}")
        elif roll < 0.95:
            self.lines.append(f"x-presser-mode {rng.choice(['on', 'off', 'auto'])}")
        elif roll < 0.97:
            self.lines.append("pause")
        else:
            self.stitches()


def random_knitout(seed: int, steps: int = 120) -> str:
    rng = random.Random(seed)
    low = rng.choice([-20, 0, 1, 5])
    high = low + rng.choice([12, 60, 150, 320])  # 320: runs longer than 255 pixels
    writer = _Writer(rng, low, high)
    for _ in range(steps):
        writer.step()
    writer.release()
    for carrier in list(writer.active):
        writer.take_out(carrier)
    return HEADER + "\n".join(writer.lines) + "\n"
