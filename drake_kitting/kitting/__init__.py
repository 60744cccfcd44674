"""The main job, joining the two layers: one kitting cycle (``trial``), its scoring, the paper's
experiments, Monte Carlo, the teach of a part's feature and place, and the plots."""
