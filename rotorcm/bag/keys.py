"""The well-known ``custom_data`` keys of rotorcm bags (one definition, no rclpy).

rosbag2 ``custom_data`` is a string -> string map in the bag's metadata. rotorcm writes
these keys and reads them back; every writer and reader imports them from here.
"""

from __future__ import annotations

__all__ = [
    "DEMO_KEY",
    "EXCITATION_KEY",
    "IDENTIFICATION_KEY",
    "IMPORT_KEY",
    "MODEL_KEY",
    "PRESET_KEY",
    "RUN_KEY",
    "SIM_PARAMS_KEY",
    "VERSION_KEY",
]

#: model parameters of a simulated run (JSON object, SI units), ``rotorcm simulate``
SIM_PARAMS_KEY = "rotorcm.sim_params"
#: simulator model name (``ball_bearing`` or ``gas_journal``)
MODEL_KEY = "rotorcm.model"
#: bearing preset of a simulated run (e.g. ``jis6306``)
PRESET_KEY = "rotorcm.preset"
#: rotorcm version that wrote the bag
VERSION_KEY = "rotorcm.version"
#: run settings of a simulated bag (JSON: duration_s, discard_s, sample_rate_hz, chunk_samples)
RUN_KEY = "rotorcm.run"
#: import metadata of ``rotorcm import`` (JSON object: source file, format, units, ...)
IMPORT_KEY = "rotorcm.import"
#: stepped-sine schedule of an excitation bag (JSON, stream times in s)
EXCITATION_KEY = "rotorcm.excitation"
#: identification settings of an excitation bag (JSON: mass_kg, response_channels)
IDENTIFICATION_KEY = "rotorcm.identification"
#: marker of a bag written by ``rotorcm demo`` (free text)
DEMO_KEY = "rotorcm.demo"
