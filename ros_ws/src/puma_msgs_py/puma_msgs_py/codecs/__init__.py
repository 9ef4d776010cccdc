"""Hardware-word and stamp codecs (pure: numpy and the standard library only).

``import puma_msgs_py.codecs`` needs no ROS package. The message conversions, which import the
standard message classes, live in :mod:`puma_msgs_py.codecs.messages` and are not re-exported
here for that reason.

- :mod:`~puma_msgs_py.codecs.encoder`: joint angle ↔ encoder count ↔ 16-bit counter word,
  unwrapping (thesis §8.2.1).
- :mod:`~puma_msgs_py.codecs.dac_adc`: motor volts ↔ 12-bit DAC word through the ×4 amplifier,
  potentiometer volts ↔ 12-bit ADC word (thesis §8.1.2, §8.2.2).
- :mod:`~puma_msgs_py.codecs.stamps`: header stamp ↔ nanoseconds ↔ step index.
"""

from puma_msgs_py.codecs.dac_adc import (
    ADC_BITS,
    DAC_BITS,
    AdcSpec,
    DacSpec,
    adc_word_to_volts,
    adc_words_to_volts,
    dac_word_to_volts,
    dac_words_to_volts,
    volts_to_adc_word,
    volts_to_adc_words,
    volts_to_dac_word,
    volts_to_dac_words,
)
from puma_msgs_py.codecs.encoder import (
    ENCODER_BITS,
    CountUnwrapper,
    EncoderSpec,
    count_to_joint_angle,
    counts_to_joint_angles,
    joint_angle_to_count,
    joint_angle_to_word,
    joint_angles_to_counts,
    unwrap,
    unwrap_words,
    wrap,
    wrap_counts,
)
from puma_msgs_py.codecs.stamps import (
    NS_PER_S,
    check_period_ns,
    ns_to_sec_nanosec,
    ns_to_step,
    seconds_to_ns,
    stamp_to_ns,
    step_to_ns,
)

__all__ = [
    "ADC_BITS",
    "DAC_BITS",
    "ENCODER_BITS",
    "NS_PER_S",
    "AdcSpec",
    "CountUnwrapper",
    "DacSpec",
    "EncoderSpec",
    "adc_word_to_volts",
    "adc_words_to_volts",
    "check_period_ns",
    "count_to_joint_angle",
    "counts_to_joint_angles",
    "dac_word_to_volts",
    "dac_words_to_volts",
    "joint_angle_to_count",
    "joint_angle_to_word",
    "joint_angles_to_counts",
    "ns_to_sec_nanosec",
    "ns_to_step",
    "seconds_to_ns",
    "stamp_to_ns",
    "step_to_ns",
    "unwrap",
    "unwrap_words",
    "volts_to_adc_word",
    "volts_to_adc_words",
    "volts_to_dac_word",
    "volts_to_dac_words",
    "wrap",
    "wrap_counts",
]
