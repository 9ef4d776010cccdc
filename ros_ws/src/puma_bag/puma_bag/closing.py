"""The ``with`` protocol shared by the bag's readers and writers: the block closes them."""

from __future__ import annotations

from types import TracebackType
from typing import Self


class Closing:
    """A resource with ``close()`` that a ``with`` block closes, also on an exception."""

    def close(self) -> None:
        """Release the resource; the subclass says what that means."""
        raise NotImplementedError

    def __enter__(self) -> Self:
        """Return the resource itself."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the resource."""
        self.close()
