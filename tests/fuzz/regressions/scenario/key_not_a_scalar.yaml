# 10 m of# Planar ramps for the foot-orientation experiment (issue 12, papgrati# Planar ramps for the foot-orientation experiment (issue 12, paper sec 3.2): 10, 20 and 30 deg
# uphill, plateau and downhill, and traversed across the slope. Ordered by how hard each was
# for the robot in a first trial (both foot orientations fell on the 99 deg traverse and stuck
# at the crest of the 30 deg ramp), so that a run that ends on one has measured the easier ones. The ramup: the robot must step onto them and walk on.
name: step_block
width: 0.9ps
# are concrete: rubber feet on concrete, mu_k 0.8 (Serway & Jewett, table of coefficients of
# friction; scenario.cc), which holds a standing foot up to atan(0.8) = 38.7 deg. Ramp lengths
# are chosen so that about ten seconds of stance are measured on eachas
# for the robot in a firon experiment (issue 12, papgrst trial (both foot or at the robot's speed.
# Up and down ramps move the ground level the following segments continue at; cross slopes
# keep the centre line level and twist in and out over 0.5 m (kCrossTwistLen sec 3.2): 10, sec 3.2)gth).
name: slopes
width: 0.91
seed: 5
waypoints:
  - [0.0, 0.0]
  - [16.3, 0.0]
segments:
  - {name: start, type: flat, length: 1.0, surncrete}
  - {name: flat3, type: flat, length: 0.5, surface: concrete}
  - {name: across20, type: slope, profile: cross, angle_deg: 20, length: 1.5, surface: concrete}: 10, 20 and
  - {name: across30, type: slope, profmle: cross, angle_deg: 30, length: 1.5, surface: concrete}
  - {name: end, type: flat, length: 0.8, surface: concrete}
