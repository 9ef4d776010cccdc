"""Interface-card emulation (thesis ch. 8): counters, index reset, pots, DACs, brakes, watchdog.

Plain Python (no rclpy): the board node and offline loops step :class:`Board` once per sample.

- :mod:`~puma_sim.board.spec`: :class:`JointCalibration`, :class:`BoardSpec` and the strict
  loader of ``data/board.yaml`` (gear ratios and joint ranges from the plant's file).
- :mod:`~puma_sim.board.card`: :class:`Board` (``sense`` → ``command`` → ``actuate``) and
  :class:`BoardOutput`.
- :mod:`~puma_sim.board.link`: :class:`LinkFaults`, faults injected on the card's links.
- :mod:`~puma_sim.board.errors`: :class:`BoardSpecError`, :class:`BoardInputError`.
"""

from puma_sim.board.card import Board, BoardOutput
from puma_sim.board.errors import BoardError, BoardInputError, BoardSpecError
from puma_sim.board.link import LinkFaults
from puma_sim.board.spec import BoardSpec, JointCalibration, load_board_spec, parse_board_spec

__all__ = [
    "Board",
    "BoardError",
    "BoardInputError",
    "BoardOutput",
    "BoardSpec",
    "BoardSpecError",
    "JointCalibration",
    "LinkFaults",
    "load_board_spec",
    "parse_board_spec",
]
