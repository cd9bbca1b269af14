"""The bench: one device interface for the virtual and a real plant, a real-time loop, controllers for it.

Modules, one concept each:

- :mod:`~workbook.lab.device`        the :class:`Device` interface, :class:`DeviceInfo`, :class:`Sample`
- :mod:`~workbook.lab.virtual`       the virtual benches (two-mass testbed, linear axis) behind it
- :mod:`~workbook.lab.protocol`      the line protocol (the one specification), frames and CRC-8
- :mod:`~workbook.lab.serial_device` a board speaking the protocol over a serial port (pyserial)
- :mod:`~workbook.lab.emulator`      the protocol served on a pseudo-terminal by a virtual bench
- :mod:`~workbook.lab.benches`       one setting picks the bench: virtual, emulator, or a board's port
- :mod:`~workbook.lab.controllers`   the loop's controllers: LP profile playback, impulse law, pulse feedback, PD
- :mod:`~workbook.lab.runner`        ``run(device, controller, dt, duration)``: timing, stops, the log
- :mod:`~workbook.lab.export_c`      controllers exported to C (``python -m workbook export-c``)
"""
from .controllers import ImpulseLaw, PDPosition, ProfilePlayback, PulseCorrection, Sequence
from .device import FULL_SCALE, Device, DeviceError, DeviceInfo, Sample
from .runner import LabRun, TimingStats, run
from .virtual import VirtualDevice, linear_axis_bench, two_mass_bench

__all__ = ["FULL_SCALE", "Device", "DeviceError", "DeviceInfo", "Sample", "VirtualDevice", "linear_axis_bench",
           "two_mass_bench", "LabRun", "TimingStats", "run", "ImpulseLaw", "PDPosition", "ProfilePlayback",
           "PulseCorrection", "Sequence"]
