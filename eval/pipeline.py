"""``beast-pipeline``: every stage in order, with the same overrides.

Stages so far: augment. Later issues append train, eval and packaging here (it lives in
`eval` because only `eval` may import every other package).
"""

from __future__ import annotations

from augment.cli import main as augment_main


def main() -> None:
    augment_main()


if __name__ == "__main__":
    main()
