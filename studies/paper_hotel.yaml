# The seed paper's case: an 8-car A-type metro train (6M+2T) on the Table 2
# steel-spring floating-slab track, over a two-track tunnel under a hotel.
name: paper_hotel
seed: 2019
train:
  preset: a_type_6m2t
  speed: 80 km/h
  model: spatial
track:
  preset: seed_fst
irregularity:
  preset: seed_us6_sato
solver:
  time_step: 1.0e-4 s
site:
  preset: seed_hotel
assessment:
  standard: jgj_t170
  zone: 1
  period: night
# `fstopt simulate` also runs the case at 140 km/h and draws the two side by side (the seed's Fig. 9)
# in comparison.png; the 140 km/h results go to compare/. Sweeps ignore this block.
compare:
  train.speed: 140 km/h
