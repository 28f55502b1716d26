"""The four hands of the paper (egg, wing screw, water bottle, scissors) as designs.

Takes: the reference grammar and the stages that shape and cover a hand. Gives: each hand's
derivation (the paper's appendix), its shape edits (the paper's words on each design) and its
sensor covers, as the design files ``handloom example`` writes.

Open ``hands`` first; ``shapes`` and ``sensors`` give each hand's shape and sensors sections.
"""
