"""A small activity profile for the commands that walk one: two bins of bouts and rests."""

TWO_BINS = """
name = "two bins"
source = "test"
[[bout]]
cycles = [2, 4]
value = 3
probability = 1.0
[[rest]]
seconds = [10, 40]
value = 20
probability = 1.0
"""
