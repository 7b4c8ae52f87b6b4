# The radsearch CLI client and the PlannerClient / TrainerClient libraries land here.
