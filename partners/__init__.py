"""Human-modelled partner models: players that respond to what the other seat does.

``naive.NaiveParticipant`` stands for one of the paper's naive participants: it
also proposes, learns and gets bored (what it learns of its options:
``options``), and its parameters vary with the seed.
"""
