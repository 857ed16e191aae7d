"""Contact mechanics of the nut-runner sleeve: the force-perception MDP and the moves it drives."""
