"""Test-suite order (issue 14): the end-to-end simulations first.

pytest-xdist hands tests to its workers in collection order; starting with the longest (the
``slow`` mark) keeps one worker from being left alone with a long simulation at the end.
"""


def pytest_collection_modifyitems(config, items):
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
