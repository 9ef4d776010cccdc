"""The evaluation campaign of thesis chapter 7 (``puma evaluate``): plain modules, no rclpy.

:mod:`~puma_tools.evaluation.grading` (Table 7.1's grades and points), :mod:`~.thesis` (Table
7.2 as data), :mod:`~.robustness` (the gain sweep's scaling rule and verdict), :mod:`~.cases`
(one test of one law, offline or through the node graph), :mod:`~.cache` (resumable results),
:mod:`~.campaign` (every law's tests, in parallel; grades, points, ranks), :mod:`~.results`
(one law's result), :mod:`~.disagreements` (where ours differ from the thesis's) and
:mod:`~.report` (Markdown, figures, JSON).
"""
