"""Interface-card emulation (thesis ch. 8): counters, index reset, pots, DACs, brakes, watchdog.

Plain Python (no rclpy): the board node and offline loops step :class:`Board` once per sample.
The card's spec and calibration (:class:`~puma_description.board.BoardSpec`) belong to the
robot's description.

- :mod:`~puma_sim.board.card`: :class:`Board` (``sense`` → ``command`` → ``actuate``) and
  :class:`BoardOutput`.
- :mod:`~puma_sim.board.link`: :class:`LinkFaults`, faults injected on the card's links.
- :mod:`~puma_sim.board.errors`: :class:`BoardInputError`.
"""

from puma_sim.board.card import Board, BoardOutput
from puma_sim.board.errors import BoardError, BoardInputError
from puma_sim.board.link import LinkFaults

__all__ = ["Board", "BoardError", "BoardInputError", "BoardOutput", "LinkFaults"]
