# The interface card (Gibbs 1991, ch. 8) for joints 1-3: its facts, SI units throughout.
#
# Not repeated here (they come from the plant's file, data/puma560.yaml, at load time):
# - gear ratios N (motors.gear_ratio): the encoder sits on the motor shaft, θm = N·q;
# - joint ranges (joint_limits): the pot calibration below is stated against them.
#
# Sections
# - encoders, dac, adc: the hardware as built (thesis §8.1.2, §8.2.1, §8.2.2, §4.3.4).
# - calibration: what the real DSP software would also know about the robot (pot scale, where
#   the index pulses sit). puma_dsp's homing reads the same numbers through load_board_spec().
# - emulation: facts of this emulated robot that the DSP does not know (the pot's error, the
#   board's watchdog).

encoders:
  # §8.2.1: "Almost all the PUMA 560 joints, with the exception of joint 2 which has 800 state
  # changes per revolution, produce 1000 state changes per motor revolution" (A/B quadrature
  # edges). Counts per joint rad = S·N/(2π): 9964.9, 13727.4, 8547.6.
  states_per_rev: [1000, 800, 1000]
  # §8.2.1: a 16-bit up/down counter (four cascaded 4-bit counters); words wrap mod 65536.
  # Joint 2's 270° range is 64 689 counts, 847 short of the modulus.
  counter_bits: 16

dac:
  # §8.1.2: the LSI analog card's output channels have 12-bit resolution; §8.2.2: the PUMA
  # amplifiers take ±10 V. Words are signed −2048..2047 (puma_msgs_py.codecs.dac_adc).
  bits: 12
  full_scale_volts: 10.0            # V, the DAC spans ±10 V
  # §4.3.4: a ×4 power amplifier behind the DAC, motor voltage bounded at ±40 V
  # (the same bound as the plant file's voltage_limit).
  amplifier_gain: 4.0               # motor V per DAC V
  amplifier_limit_volts: 40.0       # V at the motor terminals

adc:
  # §8.1.2: 12-bit input channels; §8.2.1: the pot runs between ground and +5 V.
  bits: 12
  low_volts: 0.0                    # V
  high_volts: 5.0                   # V

calibration:
  # Pot volts at the [lower, upper] joint limit, per joint (V). §8.2.1: the pot gives 0..5 V over
  # 360° and is geared to turn less than 360° over the joint's sweep; assumed here: each joint's
  # range maps linearly onto 0.25..4.75 V (324° of pot, a 0.25 V margin at each end). With the
  # plant's ranges this gives pot_volts_per_rad = 0.8057, 0.9549, 0.9549 V/rad and
  # pot_volts_at_zero = 2.5, 4.0, 1.0 V (derived by the loader, not repeated here).
  pot_volts_at_limits:
    - [0.25, 4.75]
    - [0.25, 4.75]
    - [0.25, 4.75]
  # Joint angle of one index pulse, as a fraction of a motor revolution (0 <= f < 1): the index
  # pulses sit at q = (f + n)·2π/N, n integer (§8.2: "a pulse on every motor rotation").
  # Assumed (the thesis gives no phase): 0.3, 0.55, 0.8 rev = 0.03011, 0.03205, 0.09359 rad.
  index_offset_motor_revs: [0.3, 0.55, 0.8]

emulation:
  # Fixed calibration error of each pot (V), added to the true pot voltage before the ADC.
  # §8.2: "the inaccuracy in the potentiometer reading is much less than ±1/2 of a motor
  # revolution", which is 0.0404, 0.0278, 0.0559 V here; these are 0.25, 0.43, 0.14 of that.
  pot_error_volts: [0.010, -0.012, 0.008]
  # Consecutive sample periods without a fresh command word after which a joint's output is set
  # to 0 V and the brake line is dropped (latched until the enable is toggled). An emulation
  # safeguard: the thesis's card has none (the MFU only monitors amplifier current/temperature).
  watchdog_periods: 3
