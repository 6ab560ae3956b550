"""The reinforcement-learning core: envs, models, agents, learning, the compiled kernel, evaluation, policy maps and the grid search."""
