"""Every experiment in one place: jobs and their regrouping, the process pool, sweeps, the
comparison, the paper reproduction, the ablation, the stack study, the regression setting, the
oracle fits and the truth check. A study returns numbers; ``report/`` writes them."""
