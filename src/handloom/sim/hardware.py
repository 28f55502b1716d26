"""The numbers of the hardware a simulated hand is made of, each with where it comes from.

docs/simulation.md lists them in a table; change a number here and there together.
"""

from __future__ import annotations

from dataclasses import dataclass

from handloom.parts.dimensions import DIMENSIONS


@dataclass(frozen=True)
class Motor:
    """A Dynamixel XM430-W350 (ROBOTIS e-Manual, XM430-W350 specifications) at 12 V."""

    name: str = "Dynamixel XM430-W350"
    gear_ratio: float = 353.5  # e-Manual: 353.5 : 1
    stall_torque: float = 4.1  # N·m at 12 V, 2.3 A (e-Manual)
    no_load_speed: float = 46.0 * 2 * 3.141592653589793 / 60  # 46 rpm at 12 V, in rad/s
    # Current-based position mode (the authors' HandMotorCode: goal current 2.0 A, limit 2.5 A):
    # the torque a goal current allows, scaled from the stall point (4.1 N·m at 2.3 A).
    goal_current: float = 2.0  # A
    stall_current: float = 2.3  # A
    standby_current: float = 0.04  # A, the e-Manual's (drawn whatever the load)
    # The position loop: full goal-current torque at this error. Not a datasheet number: the
    # servo's internal PID gains are in its own units; this stiffness holds a finger within a
    # fraction of a degree against its cables' pretension.
    full_torque_error: float = 0.05  # rad
    # The rotor's inertia, which the gearbox multiplies by its ratio squared. ROBOTIS publishes
    # none. Estimate: MuJoCo Menagerie's system-identified MX-64/MX-106 (200-225 : 1) have an
    # armature of 0.005 kg·m², a rotor of about 1e-7 kg·m²; the XM430's smaller coreless motor
    # is taken as half that.
    rotor_inertia: float = 0.5e-7  # kg·m², an estimate
    # The gearbox's dry friction at the horn: the identified MX-series' frictionloss (0.1 N·m,
    # Menagerie dynamixel_2r), taken for the XM430 as well (an assumption).
    gear_friction: float = 0.1  # N·m at the horn

    @property
    def torque_limit(self) -> float:
        """The torque of the goal current (current-based position mode), N·m."""
        return self.stall_torque * self.goal_current / self.stall_current

    @property
    def torque_constant(self) -> float:
        """N·m per ampere at the horn: the stall point's ratio (1.78 N·m/A)."""
        return self.stall_torque / self.stall_current

    @property
    def back_emf_damping(self) -> float:
        """N·m·s/rad at the horn: the slope of the speed-torque line, stall torque over no-load
        speed (a DC motor's k_t²/R, through the gearbox). Torque falls by this much per rad/s."""
        return self.stall_torque / self.no_load_speed

    @property
    def reflected_inertia(self) -> float:
        """kg·m² at the horn: the rotor's inertia times the gear ratio squared."""
        return self.rotor_inertia * self.gear_ratio**2

    @property
    def kp(self) -> float:
        return self.torque_limit / self.full_torque_error


@dataclass(frozen=True)
class CableSpec:
    """The Spectra (UHMWPE) cable of the bill of materials."""

    diameter: float = DIMENSIONS.cable_diameter / 1000  # m (0.8 mm, bom.csv)
    # UHMWPE fibre's tensile modulus is about 100 GPa; a braid's yarns fill about half its
    # section, so a braided line stretches like EA ≈ 100 GPa × ½ × its area.
    modulus: float = 100e9  # Pa
    fill: float = 0.5
    pretension: float = 25.0  # N, the paper's "approx. 20-30 N" (Fabrication, Hand Structure)
    damping: float = 20.0  # N·s/m, internal damping of the line so it does not ring
    # Sliding through its printed channels and over the pins' wraps: the capstan law
    # T_out = T_in·e^(-μθ). UHMWPE's friction is low (0.05-0.2 on most surfaces); on printed
    # nylon an assumption.
    friction: float = 0.15

    @property
    def axial_stiffness(self) -> float:
        """EA in newtons: tension per unit strain."""
        return self.modulus * self.fill * 3.141592653589793 * (self.diameter / 2) ** 2


@dataclass(frozen=True)
class SpoolSpec:
    radius: float = DIMENSIONS.spool_diameter / 2000  # m (20 mm spool, bom.csv)
    offset: float = DIMENSIONS.motor_spool_offset / 1000  # m, mounting face to spool


@dataclass(frozen=True)
class Material:
    name: str = "Onyx"
    density: float = DIMENSIONS.onyx_density * 1000  # kg/m³ (1.2 g/cm³, the BOM's mass)
    friction: float = 0.5  # nylon on nylon and on a cotton/nylon knit, dry (typical 0.3-0.6)


@dataclass(frozen=True)
class Pin:
    """A joint's steel dowel turning in its printed hole: dry friction at the pin's radius under
    the cables' pull on it."""

    radius: float = DIMENSIONS.pin_diameter / 2000  # m (3 mm dowel, ISO 2338)
    friction: float = 0.25  # steel on nylon, dry (typical 0.2-0.3): an assumption


TIMESTEP = 0.0005  # s: the stiffest mode (a cable's stretch against a fingertip) needs ≤ 1 ms
MOTOR = Motor()
CABLE = CableSpec()
SPOOL = SpoolSpec()
ONYX = Material()
PIN = Pin()
