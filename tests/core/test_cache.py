"""The bounded memo: it keeps at most its size, the most recently used, and hands back what
it was given (the memo of the finite-element meshes is tested against fresh builds in
tests/fem/test_meshes.py)."""

import pytest

from powderbreak.cache import Memo


def test_memo_is_bounded_and_drops_the_least_recently_used():
    memo, built = Memo(maxsize=3), []

    def build(k):
        built.append(k)
        return {"key": k}
    for k in (1, 2, 3):
        memo.get(k, lambda k=k: build(k))
    first = memo.get(1, lambda: build(1))            # kept: not built again, now the newest
    memo.get(4, lambda: build(4))                    # drops 2, the least recently used
    assert built == [1, 2, 3, 4] and len(memo) == 3 and first == {"key": 1}
    memo.get(2, lambda: build(2))
    assert built == [1, 2, 3, 4, 2] and len(memo) == 3
    memo.clear()
    assert len(memo) == 0


@pytest.mark.parametrize("size", [0, -1, 1.5, True])
def test_memo_size_must_be_a_whole_number(size):
    with pytest.raises(ValueError, match="maxsize"):
        Memo(size)
