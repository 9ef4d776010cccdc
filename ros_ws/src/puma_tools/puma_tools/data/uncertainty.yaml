# The default spreads of `puma evaluate --monte-carlo`: each plant parameter of puma560.yaml
# (path as in that file) or the payload test's mass, as a relative error: normal (spread = one
# standard deviation, clipped at 3) or uniform (spread = the half width), or {same_as: P}, the
# factors drawn for P above it. Each joint's or link's element is drawn on its own. The laws keep the nominal model; only the plant varies.
# Not varied: the gear ratios (tooth counts, exact), gravity, the link lengths (machined,
# < 0.1 %), and the sensors (ideal in the thesis's simulation; the card's quantisation is
# deterministic).

# Bejczy weighed the links; the published PUMA 560 sets disagree by a few per cent on the
# masses (Corke & Armstrong-Hélouvry 1994, "A search for consensus among model parameters
# reported for the PUMA 560 robot").
links.mass: {distribution: normal, spread: 0.05}
# Centres of mass and second moments were computed from geometry, not measured: the same survey
# finds 10-30 % between sets; 10 % (1 sd) puts most of them within 2 sd.
links.com: {distribution: normal, spread: 0.05}
links.gyration_sq: {distribution: normal, spread: 0.10}
# Armature resistance: copper's +0.39 %/K takes a winding from 20 °C to 60 °C up 16 %.
motors.resistance: {distribution: uniform, spread: 0.15}
# Armature inductance: the motor maker's tolerance band, ±10 %.
motors.inductance: {distribution: uniform, spread: 0.10}
# Actuator inertias "from the literature" (puma560.yaml): the survey's sets differ by ~10 %.
motors.actuator_inertia: {distribution: normal, spread: 0.10}
# Viscous friction moves with temperature and lubrication; Armstrong's measurements on the
# PUMA vary by a factor of ~2 between joints and runs: ±50 %.
motors.friction: {distribution: uniform, spread: 0.50}
# Torque and back-EMF constants: the magnets' tolerance and their −0.2 %/K, ±5 % (1 sd). One
# magnet sets both (in SI units a motor's kt in N·m/A equals its ke in V·s/rad), so the
# back-EMF constant takes the torque constant's factor.
motors.torque_constant: {distribution: normal, spread: 0.05}
motors.emf_constant: {same_as: motors.torque_constant}
# The payload test's 2.5 kg is the rated load; a real tool or part is known to ±20 %.
payload.mass: {distribution: uniform, spread: 0.20}
