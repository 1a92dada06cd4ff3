# The whole study: shape families → simulated datasets → trained models → evaluations → reports.
#
# Stage names are KIND/NAME. `defaults` gives every parameter of every kind its value (with a
# one-line comment); stages set what differs; `profiles` lay values over both (by kind, or by full
# stage name). Without `--profile`, `default` applies: a laptop-sized run of everything.
# Units: metres, seconds, kilograms, radians (degrees where a name says so).

seed: 2018   # root of every random stream; each stage's seed is derived from it and the stage name

defaults:
  shapes:
    family: cuboid            # cuboid | cylinders | mugs | trashcans | mesh_dir
    count: null               # objects; null = the family's own (1 / 200 / 37 / 47)
    label: null               # name in object ids; null = the family's name
    points_per_object: 1024   # surface points sampled per object
    test_fraction: 0.2        # objects held out for testing (as the original's 80/20 split)
    val_fraction: 0.1         # of the training objects, held out for validation
    segments: 48              # points around a round cross-section
    voxel_size: 0.025         # m, grid of the robust solid for meshes that are not closed
    cuboid: {size: [0.6, 0.6, 0.6]}   # m, the Cuboids family's box (the original's cube)
    cylinder:                 # ranges [lo, hi] of the Cylinders family
      radius: [0.05, 0.3]     # m
      height: [0.04, 0.6]     # m
      aspect: [0.1, 3.0]      # height / diameter, log-uniform
    mug:                      # ranges of the Mugs family
      radius: [0.035, 0.055]  # m, outer radius at the rim
      taper: [0.75, 1.0]      # bottom radius / rim radius
      height: [0.08, 0.13]    # m
      wall: [0.003, 0.006]    # m
      base: [0.006, 0.012]    # m
      handle_width: [0.005, 0.0075]   # m, half-width of the handle tube
      handle_flatness: [0.6, 1.0]     # tube half-thickness / half-width
      handle_reach: [0.018, 0.035]    # m, how far the handle reaches out of the wall
      handle_span: [0.45, 0.75]       # fraction of the height between the attachments
      handle_centre: [0.45, 0.6]      # fraction of the height at the handle's middle
    trashcan:                 # ranges and probabilities of the Trashcans family
      round_probability: 0.5  # round cross-section, else a rounded rectangle
      radius: [0.12, 0.22]    # m, top radius or half-width
      depth: [0.55, 1.0]      # rectangular: half-depth / half-width
      corner: [0.15, 0.5]     # rectangular: corner radius / smaller half extent
      height: [0.28, 0.6]     # m, wall height
      taper_probability: 0.5  # tapered wall, else straight
      taper: [0.7, 0.92]      # bottom size / top size
      wall: [0.003, 0.01]     # m
      base: [0.005, 0.02]     # m
      lid_probability: 0.35   # half the lids closed, half with an opening
      lid_thickness: [0.012, 0.04]    # m
      lid_overhang: [0.002, 0.012]    # m
      lid_opening: [0.35, 0.7]        # opening size / inside size
      rim_probability: 0.4    # rolled rim on a can without a lid
      rim_width: [0.005, 0.015]       # m
      rim_height: [0.01, 0.03]        # m
      foot_probability: 0.3   # a recessed bottom standing on a foot ring
      foot_height: [0.005, 0.02]      # m, depth of the recess
      foot_width: [0.01, 0.03]        # m, width of the ring
    mesh_dir: ""              # folder of .obj/.stl/.ply files for family mesh_dir
    z_up: false               # imported meshes are z-up (rotated to y-up)
    rest_poses: 8             # imported meshes: orientations lowered in (the file's own, then seeded); each distinct resting face is an object; 0 keeps the file's pose
    mesh_scale: 1.0           # factor from file units to metres
    on_bad_mesh: fail         # fail | skip a mesh file that cannot be used
    size: unit_diagonal       # unit_diagonal (ShapeNet's, the report's: every object but the cube scaled to a 1 m bounding-box diagonal) | real_world

  simulate:
    simulations: 10000        # simulations in the dataset (the report: about 10 000)
    friction: 0.07            # effective Coulomb coefficient (the original data decelerates at ≈0.69 m/s²)
    friction_model: coulomb   # coulomb | rapier_coulomb | rapier_simplified
    friction_points: inset    # coulomb's friction points: inset (the original's spin) | corners (exact, the corner and rim laws)
    friction_inset: 0.9       # inset points at this fraction of the corners' distance from the footprint's centre
    density: 25.0             # kg/m³, the same for every object (mass ∝ volume)
    scale: [0.5, 1.5]         # independent per-axis scale factor range
    speed: [1.0, 2.0]         # m/s, initial speed the impulse gives
    force_dist_max: 0.2       # m, largest sideways turn of the impulse off the centre line
    record_every: 10          # physics steps (1/60 s) between recorded frames
    rest_speed: 1.0           # m/s, at rest (the end) below this speed …
    rest_omega: 1.0           # rad/s, … and this angular speed …
    rest_steps: 120           # … for this many physics steps (2 s: the original's sleeping rule)
    moving_speed: 0.01        # m/s, a frame moves (and may be kicked) at this speed …
    moving_omega: 0.02        # rad/s, … or this angular speed
    max_duration: 7.0         # s, not at rest by then: discarded and redrawn
    max_tilt_deg: 20.0        # degrees of tilt beyond which the object fell over: redrawn
    max_redraws: 100          # redraws of one simulation before the stage fails
    test_fraction: 0.2        # simulations of a one-object family (split `any`) held out for testing
    val_fraction: 0.1         # of the rest, held out for validation
    perturb: false            # perturb every trajectory once (anomaly data)
    perturb_linear: 0.2       # m/s, radius of the disk the velocity kick is drawn from
    perturb_angular: 0.2      # rad/s, the yaw-rate kick is this times U(0, 1)
    unperturbed_twins: false  # with perturb, as many unperturbed simulations again
    plot_trajectories: 12     # trajectories drawn in the dataset's figure
    on_unstable: skip         # skip | fail objects that cannot stand upright (skipped ones are named in the log and summary.json)

  combine:
    plot_trajectories: 12     # trajectories drawn in the combined dataset's figure

  train:
    seeds: 1                  # replicates, each trained with its own seed (NAME, NAME@1, …); tables show mean ± sd
    model: lstm               # rnn | gru | lstm | mlp | no_rnn
    layers: null              # stacked cells (mlp/no_rnn: FC layers); null = 3 (recurrent) or 4
    hidden: 128               # units per cell or layer
    points: 256               # points per cloud fed to the encoder
    encoder: [64, 64, 64, 128, 1024]   # PointNet per-point widths before the max pool
    head: [1024, 512, 128, 32, 9]      # shape head widths; the last is the shape feature size
    window: 15                # transitions per training window (16 frames)
    batch: 64                 # windows per step
    steps: 2500               # optimiser steps (the default profile: about 3 min per LSTM-3 model on two cores)
    lr_start: 1.0e-3          # learning rate at step 0
    lr_end: 1.0e-5            # learning rate at the last step (the report's)
    lr_schedule: exponential  # exponential (the report) | staircase (the original code)
    decay_rate: 0.75          # staircase: factor per decay
    decay_samples: 200000     # staircase: windows per decay
    bn_decay_samples: null    # windows per halving of (1 − batch-norm EMA decay); null = a sixth of the run's, so it reaches its cap as the original's did over its run (200000 of 3 M)
    windows_per_cloud: 4      # windows of one simulation sharing one encoder pass (1 = the paper's computation)
    train_points: null        # points drawn from each cloud per step; null = all
    val_every: 250            # steps between validation losses
    val_windows: 512          # validation windows
    checkpoint_every: 200     # steps between checkpoints (a killed training resumes from the last)
    xavier_output_bias: false # start the output bias Xavier-random as the original did (else zero)
    warmup: 0                 # recurrent: steps run on the first input before predicting (0 = the report's zero state)
    nll_beta: 0.0             # β-NLL: each term weighted by σ^2β (0 = the report's plain NLL; 0.5 evens out the steps)
    rest_frames: 12           # frames at rest counted after each trajectory when windows are drawn (2 s: the original's sleep tail), so models learn to stop
    heading_frame: false      # beyond the report: learn in each trajectory's heading frame (v0 on +x, ω0 ≥ 0)
    standardise: false        # beyond the report: step models see and predict each dimension over its RMS
    integrate_pose: false     # beyond the report: pose from the predicted velocities at inference (true | position: yaw still summed)
    rest_rule: null           # beyond the report: {speed: m/s, omega: rad/s}: a rollout stops at the first predicted state below both
    input_noise: 0.0          # beyond the report (with standardise): training inputs perturbed by this many per-frame changes, targets from the perturbed input
    physics_prior: false      # beyond both (docs/hybrid.md): the `physics` input's fitted baseline steps each state, the network predicts the residual
    prior_residual: true      # with physics_prior: the network predicts the residual (true) or, fed the physics' change only as an input, the whole change (false)

  evaluate:
    horizons: [15, 25, 40]    # steps at which Single and Multi errors are measured
    per_step_horizon: 40      # rollout whose error is kept at every step (Figure 5)
    final_state: true         # also measure the rest-state error (Table 3)
    final_max_steps: 60       # cap on the rollout to rest
    max_trajectories: 0       # test trajectories evaluated; 0 = all
    qualitative: 8            # test trajectories whose rollouts are kept for figures
    samples: 1                # sampled rollouts per qualitative trajectory
    batch: 256                # trajectories per model call
    integrate_pose: null      # step models: override the model's own pose integration (true | position | false)
    rest_rule: null           # step models: override the model's own rest rule ({speed: 0, omega: 0} = none)
    stop_step: 40             # rollout step at which the predicted motion is read …
    rest_by: 25               # … for simulations at rest by this frame (does the model stop?)

  anomaly:
    window: 26                # frames scored from frame 0 (the original: 26)
    max_per_class: 2000       # real and fake trajectories per class and split
    batch: 256                # trajectories per model call

  baseline:
    fit_simulations: 500      # training simulations the friction coefficients are fitted on
    fit_horizon: 25           # frames of each fitted trajectory (the report's Multi-25 horizon)
    support_points: 8         # points along the outline of the cloud's lowest points
    fit_rounds: 3             # rounds of the coordinate search over μ, footprint and inertia factors

  report:
    table: table1             # table1 … table4, figure3 … figure5
    rows: []                  # row label of each evaluation input, in order
    examples: 2               # figures 3 and 4: test trajectories drawn per evaluation

  study:
    title: ""                 # the table's and the figure's title
    caption: ""               # what the rows are and how they differ (opens the note)
    rows: []                  # row label of each evaluation input, in order
    measure: horizon          # horizon (errors at one step: a table and a forest plot) | curve (the error at every step, as Figure 5)
    horizon: 25               # measure horizon: the rollout step at which the errors are read

stages:
  # Shape families (the report's 1 / 200 / 37 / 47 objects).
  - name: shapes/cuboids
    params: {family: cuboid}
  - name: shapes/cylinders
    params: {family: cylinders}
  - name: shapes/mugs
    params: {family: mugs}
  - name: shapes/trashcans
    params: {family: trashcans}

  # Simulated datasets.
  - name: "simulate/{family}"
    matrix: {family: [cuboids, cylinders, mugs, trashcans]}
    inputs: {shapes: "shapes/{family}"}
  - name: simulate/trashcans-long       # larger impulses: about 40 recorded steps (Figure 5)
    inputs: {shapes: shapes/trashcans}
    params: {speed: [2.9, 3.9], max_duration: 12.0}
  - name: simulate/trashcans-perturbed  # one velocity kick per trajectory, plus unperturbed twins (Table 4)
    inputs: {shapes: shapes/trashcans}
    params: {perturb: true, unperturbed_twins: true}
  - name: combine/combined
    inputs: {datasets: [simulate/cuboids, simulate/cylinders, simulate/mugs, simulate/trashcans]}

  # Models.
  - name: "train/cylinders-{cell}"          # the report's four recurrent modules (single rnn and gru cells)
    matrix:
      cell:
        - {name: rnn, model: rnn, layers: 1}
        - {name: gru, model: gru, layers: 1}
        - {name: lstm1, model: lstm, layers: 1}
        - {name: lstm3, model: lstm, layers: 3}
    inputs: {data: simulate/cylinders}
    params: {model: "{cell.model}", layers: "{cell.layers}", seeds: 3}   # Table 1's ordering is checked over seeds
  # Figure 3's cube, as the paper's (one seed: the figure draws one). Not in `default`, whose hour
  # holds the report's models of Tables 1–4 and Figures 3 (its cylinder) and 5, lstm3+ and the
  # physics: a report's row whose evaluation a profile leaves out is not in that profile's table.
  - name: "train/cuboids-{cell}"
    except: [default]
    matrix:
      cell:
        - {name: rnn, model: rnn, layers: 1}
        - {name: gru, model: gru, layers: 1}
        - {name: lstm1, model: lstm, layers: 1}
        - {name: lstm3, model: lstm, layers: 3}
    inputs: {data: simulate/cuboids}
    params: {model: "{cell.model}", layers: "{cell.layers}"}
  - name: train/cuboids-lstm3+
    except: [default]
    inputs: {data: simulate/cuboids}
    params: {heading_frame: true, standardise: true, warmup: 1, integrate_pose: position, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4}
  - name: "train/{dataset}-lstm3"
    matrix: {dataset: [mugs, trashcans, trashcans-long]}
    inputs: {data: "simulate/{dataset}"}
    params: {seeds: 3}                       # Table 2's cells and Figure 5's band are over seeds
  - name: "train/combined-{model}"           # LSTM-3 and the two baselines (4 FC layers of 128)
    matrix:
      model:
        - {name: lstm3, kind: lstm, steps: 2500}
        - {name: mlp, kind: mlp, steps: 2500}
        - {name: no_rnn, kind: no_rnn, steps: 1250}   # one encoder pass per simulation, no work to share
    inputs: {data: combine/combined}
    params: {model: "{model.kind}", steps: "{model.steps}", seeds: 3}    # Table 3's ordering is checked over seeds

  # Beyond the report (docs/beyond-the-report.md): `lstm3+` has every improvement on.
  - name: train/cylinders-lstm3+
    inputs: {data: simulate/cylinders}
    params: {heading_frame: true, standardise: true, warmup: 1, integrate_pose: position, rest_rule: {speed: 0.05, omega: 0.3}, input_noise: 0.0, lr_start: 3.0e-3, lr_end: 1.0e-4, lr_schedule: exponential, seeds: 3}
  # The studies (profile `studies`): on Cylinders each improvement trained alone, for the ablation.
  - name: "train/cylinders-{variant}"
    only: [smoke, studies]
    matrix:
      variant:
        - {name: lstm3-heading, heading: true, standardise: false, warmup: 0, integrate: false, rest: null, noise: 0.0, lr_start: 1.0e-3, lr_end: 1.0e-5, schedule: exponential}
        - {name: lstm3-standardise, heading: false, standardise: true, warmup: 0, integrate: false, rest: null, noise: 0.0, lr_start: 1.0e-3, lr_end: 1.0e-5, schedule: exponential}
        - {name: lstm3-warmup, heading: false, standardise: false, warmup: 1, integrate: false, rest: null, noise: 0.0, lr_start: 1.0e-3, lr_end: 1.0e-5, schedule: exponential}
        - {name: lstm3+report-lr, heading: true, standardise: true, warmup: 1, integrate: position, rest: {speed: 0.05, omega: 0.3}, noise: 0.0, lr_start: 1.0e-3, lr_end: 1.0e-5, schedule: exponential}
        - {name: lstm3-staircase, heading: false, standardise: false, warmup: 0, integrate: false, rest: null, noise: 0.0, lr_start: 1.0e-3, lr_end: 1.0e-5, schedule: staircase}
        - {name: lstm3+noise, heading: true, standardise: true, warmup: 1, integrate: position, rest: {speed: 0.05, omega: 0.3}, noise: 0.5, lr_start: 3.0e-3, lr_end: 1.0e-4, schedule: exponential}
    inputs: {data: simulate/cylinders}
    params: {heading_frame: "{variant.heading}", standardise: "{variant.standardise}", warmup: "{variant.warmup}", integrate_pose: "{variant.integrate}", rest_rule: "{variant.rest}", input_noise: "{variant.noise}", lr_start: "{variant.lr_start}", lr_end: "{variant.lr_end}", lr_schedule: "{variant.schedule}", seeds: 3}
  # The budget study (reports/studies/budget.md): the faithful Cylinders LSTM-3 at larger budgets,
  # every other parameter as in `default` (2 500 steps is Table 1's own model).
  - name: "train/cylinders-lstm3-steps-{steps}"
    only: [smoke, studies]
    matrix: {steps: [5000, 10000, 20000]}
    inputs: {data: simulate/cylinders}
    params: {steps: "{steps}", seeds: 3}
  # Why Figure 5's lstm3+ curve still rises over its last ten steps (reports/studies/figure5_rise/):
  # lstm3+ trained on windows as long as the rollout (every other parameter its own).
  - name: "train/trashcans-long-lstm3+-window-{window}"
    only: [smoke, studies]
    matrix: {window: [25, 40]}
    inputs: {data: simulate/trashcans-long}
    params: {window: "{window}", heading_frame: true, standardise: true, warmup: 1, integrate_pose: position, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  # The learning-rate study (reports/studies/lr_schedule/): lstm3+ on Cylinders with its decay
  # starting at 1e-3, 2e-3 and 4e-3 beside its own 3e-3 (all ending at 1e-4), and the report's
  # 1e-3 → 1e-5 (`lstm3+report-lr`).
  - name: "train/cylinders-lstm3+-lr-{lr.name}"
    only: [smoke, studies]
    matrix:
      lr:
        - {name: 1e-3-1e-4, start: 1.0e-3}
        - {name: 2e-3-1e-4, start: 2.0e-3}
        - {name: 4e-3-1e-4, start: 4.0e-3}
    inputs: {data: simulate/cylinders}
    params: {heading_frame: true, standardise: true, warmup: 1, integrate_pose: position, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: "{lr.start}", lr_end: 1.0e-4, seeds: 3}
  # The rest rule's thresholds: friction (μ = 0.07) takes 11 cm/s and, for a unit-diagonal
  # object, about 0.5 rad/s off the motion in one frame, so below half of each it stops anyway.
  - name: "train/{dataset}-lstm3+"
    matrix: {dataset: [mugs, trashcans, trashcans-long]}
    inputs: {data: "simulate/{dataset}"}
    params: {heading_frame: true, standardise: true, warmup: 1, integrate_pose: position, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  - name: train/combined-lstm3+
    inputs: {data: combine/combined}
    params: {heading_frame: true, standardise: true, warmup: 1, integrate_pose: position, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  # Beyond both (docs/hybrid.md): the dataset's fitted physics advances each state by one frame and
  # the network, trained by lstm3+'s recipe, predicts the residual on it (the pose summed: the
  # physics' change already integrates it). A study (not in `default`), whose claims need seeds.
  - name: "train/{dataset}-hybrid"
    except: [default]
    matrix: {dataset: [cylinders, mugs, trashcans, trashcans-long]}
    inputs: {data: "simulate/{dataset}", physics: ["baseline/{dataset}"]}
    params: {physics_prior: true, heading_frame: true, standardise: true, warmup: 1, integrate_pose: false, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  - name: train/combined-hybrid
    except: [default]
    inputs: {data: combine/combined, physics: [baseline/combined]}
    params: {physics_prior: true, heading_frame: true, standardise: true, warmup: 1, integrate_pose: false, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  # The hybrid's ablation (studies): fed the physics' change but predicting the whole change, as a
  # purely learned model would, with every other choice the hybrid's.
  - name: train/cylinders-hybrid-features
    only: [smoke, studies]
    inputs: {data: simulate/cylinders, physics: [baseline/cylinders]}
    params: {physics_prior: true, prior_residual: false, heading_frame: true, standardise: true, warmup: 1, integrate_pose: false, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  # The β-NLL study (reports/studies/hybrid_beta/): the hybrid on mugs with each term of its Gaussian
  # NLL weighted by σ^2β (the weight not differentiated), every other choice the hybrid's.
  - name: "train/mugs-hybrid-beta-{beta.name}"
    only: [smoke, studies]
    matrix:
      beta:
        - {name: half, value: 0.5}
        - {name: one, value: 1.0}
    inputs: {data: simulate/mugs, physics: [baseline/mugs]}
    params: {physics_prior: true, nll_beta: "{beta.value}", heading_frame: true, standardise: true, warmup: 1, integrate_pose: false, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  # The window study (reports/studies/hybrid_window/): the β = 0.5 hybrid on mugs trained on windows
  # of 25 and 40 transitions (26 and 41 frames) instead of 15, so that it learns from its own
  # longer memory what a 25-step rollout asks of it; every other choice the β-NLL study's.
  - name: "train/mugs-hybrid-window-{window}"
    only: [smoke, studies]
    matrix: {window: [25, 40]}
    inputs: {data: simulate/mugs, physics: [baseline/mugs]}
    params: {physics_prior: true, nll_beta: 0.5, window: "{window}", heading_frame: true, standardise: true, warmup: 1, integrate_pose: false, rest_rule: {speed: 0.05, omega: 0.3}, lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}
  # Table 3's baselines trained by lstm3+'s recipe where it applies (the MLP: all but the warm
  # start, which needs a recurrent state; the no-RNN: the heading frame and the learning rate, since
  # it predicts no steps), so the report's ordering is also tested between models trained alike.
  - name: "train/combined-{model}+"
    matrix:
      model:
        - {name: mlp, kind: mlp, steps: 2500, standardise: true, integrate: position, rest: {speed: 0.05, omega: 0.3}}
        - {name: no_rnn, kind: no_rnn, steps: 1250, standardise: false, integrate: false, rest: null}
    inputs: {data: combine/combined}
    params: {model: "{model.kind}", steps: "{model.steps}", heading_frame: true, standardise: "{model.standardise}", integrate_pose: "{model.integrate}", rest_rule: "{model.rest}", lr_start: 3.0e-3, lr_end: 1.0e-4, seeds: 3}

  # The physics baseline: Coulomb friction at footprint points read off the cloud, fitted on
  # each dataset's training split (ours, not the report's).
  - name: "baseline/{dataset}"
    matrix: {dataset: [cylinders, mugs, trashcans, trashcans-long]}
    inputs: {data: "simulate/{dataset}"}
  - name: baseline/cuboids             # Figure 3's cube
    except: [default]
    inputs: {data: simulate/cuboids}
  - name: baseline/combined
    inputs: {data: combine/combined}

  # Evaluations on the test objects.
  - name: "evaluate/cylinders-{cell}"
    matrix: {cell: [rnn, gru, lstm1, lstm3]}
    inputs: {model: "train/cylinders-{cell}", data: simulate/cylinders}
  - name: "evaluate/cuboids-{cell}"
    except: [default]
    matrix: {cell: [rnn, gru, lstm1, lstm3, lstm3+]}
    inputs: {model: "train/cuboids-{cell}", data: simulate/cuboids}
  - name: "evaluate/{dataset}-lstm3"
    matrix: {dataset: [mugs, trashcans, trashcans-long]}
    inputs: {model: "train/{dataset}-lstm3", data: "simulate/{dataset}"}
  - name: "evaluate/combined-{model}"
    matrix: {model: [lstm3, mlp, no_rnn]}
    inputs: {model: "train/combined-{model}", data: combine/combined}
  - name: "evaluate/cylinders-{variant}"
    matrix: {variant: [lstm3-heading, lstm3-standardise, lstm3-warmup, lstm3+report-lr, lstm3+noise, lstm3-staircase]}
    inputs: {model: "train/cylinders-{variant}", data: simulate/cylinders}
    only: [smoke, studies]
  - name: "evaluate/cylinders-lstm3-steps-{steps}"
    only: [smoke, studies]
    matrix: {steps: [5000, 10000, 20000]}
    inputs: {model: "train/cylinders-lstm3-steps-{steps}", data: simulate/cylinders}
  - name: evaluate/cylinders-lstm3+
    inputs: {model: train/cylinders-lstm3+, data: simulate/cylinders}
  - name: "evaluate/cylinders-lstm3+-lr-{lr}"
    only: [smoke, studies]
    matrix: {lr: [1e-3-1e-4, 2e-3-1e-4, 4e-3-1e-4]}
    inputs: {model: "train/cylinders-lstm3+-lr-{lr}", data: simulate/cylinders}
  - name: evaluate/cylinders-lstm3-integrate   # the faithful weights, pose integrated from velocities
    only: [smoke, studies]
    inputs: {model: train/cylinders-lstm3, data: simulate/cylinders}
    params: {integrate_pose: true}
  - name: evaluate/cylinders-lstm3-rest        # the faithful weights, rollouts brought to rest by lstm3+'s rule
    only: [smoke, studies]
    inputs: {model: train/cylinders-lstm3, data: simulate/cylinders}
    params: {rest_rule: {speed: 0.05, omega: 0.3}}
  - name: evaluate/cylinders-lstm3+-summed     # lstm3+'s weights, position summed from predicted changes too
    only: [smoke, studies]
    inputs: {model: train/cylinders-lstm3+, data: simulate/cylinders}
    params: {integrate_pose: false}
  - name: evaluate/cylinders-lstm3+-integrated # lstm3+'s weights, yaw integrated from the yaw rate too
    only: [smoke, studies]
    inputs: {model: train/cylinders-lstm3+, data: simulate/cylinders}
    params: {integrate_pose: true}
  - name: evaluate/cylinders-lstm3+-free       # lstm3+'s weights, no rest rule
    only: [smoke, studies]
    inputs: {model: train/cylinders-lstm3+, data: simulate/cylinders}
    params: {rest_rule: {speed: 0, omega: 0}}
  - name: "evaluate/trashcans-long-lstm3+-window-{window}"
    only: [smoke, studies]
    matrix: {window: [25, 40]}
    inputs: {model: "train/trashcans-long-lstm3+-window-{window}", data: simulate/trashcans-long}
  - name: evaluate/trashcans-long-lstm3+-loose-rest   # lstm3+'s weights, a rest rule twice as loose
    only: [smoke, studies]
    inputs: {model: train/trashcans-long-lstm3+, data: simulate/trashcans-long}
    params: {rest_rule: {speed: 0.1, omega: 0.6}}
  - name: evaluate/trashcans-long-lstm3+-free         # lstm3+'s weights, no rest rule
    only: [smoke, studies]
    inputs: {model: train/trashcans-long-lstm3+, data: simulate/trashcans-long}
    params: {rest_rule: {speed: 0, omega: 0}}
  - name: "evaluate/{dataset}-lstm3+"
    matrix: {dataset: [mugs, trashcans, trashcans-long]}
    inputs: {model: "train/{dataset}-lstm3+", data: "simulate/{dataset}"}
  - name: evaluate/combined-lstm3+
    inputs: {model: train/combined-lstm3+, data: combine/combined}
  - name: "evaluate/combined-{model}+"
    matrix: {model: [mlp, no_rnn]}
    inputs: {model: "train/combined-{model}+", data: combine/combined}
  - name: "evaluate/{dataset}-hybrid"
    except: [default]
    matrix: {dataset: [cylinders, mugs, trashcans, trashcans-long]}
    inputs: {model: "train/{dataset}-hybrid", data: "simulate/{dataset}"}
  - name: evaluate/combined-hybrid
    except: [default]
    inputs: {model: train/combined-hybrid, data: combine/combined}
  - name: "evaluate/mugs-hybrid-beta-{beta}"   # the β-NLL study
    only: [smoke, studies]
    matrix: {beta: [half, one]}
    inputs: {model: "train/mugs-hybrid-beta-{beta}", data: simulate/mugs}
  - name: "evaluate/mugs-hybrid-window-{window}"   # the window study
    only: [smoke, studies]
    matrix: {window: [25, 40]}
    inputs: {model: "train/mugs-hybrid-window-{window}", data: simulate/mugs}
  - name: evaluate/cylinders-hybrid-features   # the physics' change only an input
    only: [smoke, studies]
    inputs: {model: train/cylinders-hybrid-features, data: simulate/cylinders}
  - name: evaluate/cylinders-hybrid-free       # the hybrid's weights, no rest rule
    only: [smoke, studies]
    inputs: {model: train/cylinders-hybrid, data: simulate/cylinders}
    params: {rest_rule: {speed: 0, omega: 0}}
  - name: "evaluate/{dataset}-physics"
    matrix: {dataset: [cylinders, mugs, trashcans, trashcans-long]}
    inputs: {model: "baseline/{dataset}", data: "simulate/{dataset}"}
  - name: evaluate/cuboids-physics
    except: [default]
    inputs: {model: baseline/cuboids, data: simulate/cuboids}
  - name: evaluate/combined-physics
    inputs: {model: baseline/combined, data: combine/combined}
  - name: anomaly/trashcans
    inputs: {model: train/trashcans-lstm3, data: simulate/trashcans-perturbed}
  - name: anomaly/trashcans-lstm3+
    inputs: {model: train/trashcans-lstm3+, data: simulate/trashcans-perturbed}
  - name: anomaly/trashcans-physics
    inputs: {model: baseline/trashcans, data: simulate/trashcans-perturbed}
  - name: anomaly/trashcans-hybrid
    except: [default]
    inputs: {model: train/trashcans-hybrid, data: simulate/trashcans-perturbed}

  # The report's tables and figures.
  - name: report/table1
    inputs: {evaluations: [evaluate/cylinders-rnn, evaluate/cylinders-gru, evaluate/cylinders-lstm1, evaluate/cylinders-lstm3, evaluate/cylinders-lstm3+, evaluate/cylinders-physics, evaluate/cylinders-hybrid]}
    params: {table: table1, rows: [rnn, gru, lstm1, lstm3, lstm3+, physics, hybrid]}
  - name: report/table2
    inputs: {evaluations: [evaluate/mugs-lstm3, evaluate/trashcans-lstm3, evaluate/combined-lstm3, evaluate/mugs-lstm3+, evaluate/trashcans-lstm3+, evaluate/combined-lstm3+, evaluate/mugs-physics, evaluate/trashcans-physics, evaluate/combined-physics, evaluate/mugs-hybrid, evaluate/trashcans-hybrid, evaluate/combined-hybrid]}
    params: {table: table2, rows: [mugs, trashcans, combined, mugs+, trashcans+, combined+, mugs-physics, trashcans-physics, combined-physics, mugs-hybrid, trashcans-hybrid, combined-hybrid]}
  - name: report/table3
    inputs: {evaluations: [evaluate/combined-no_rnn, evaluate/combined-mlp, evaluate/combined-lstm3, evaluate/combined-no_rnn+, evaluate/combined-mlp+, evaluate/combined-lstm3+, evaluate/combined-physics, evaluate/combined-hybrid]}
    params: {table: table3, rows: [no_rnn, mlp, lstm3, no_rnn+, mlp+, lstm3+, physics, hybrid]}
  - name: report/table4
    inputs: {evaluations: [anomaly/trashcans, anomaly/trashcans-lstm3+, anomaly/trashcans-physics, anomaly/trashcans-hybrid]}
    params: {table: table4, rows: [trashcans, lstm3+, physics, hybrid]}
  - name: report/figure3          # a cube and a cylinder, as the paper's, one column per model (`default`: the cylinder)
    inputs:
      evaluations: [evaluate/cuboids-rnn, evaluate/cuboids-gru, evaluate/cuboids-lstm1, evaluate/cuboids-lstm3, evaluate/cuboids-lstm3+, evaluate/cuboids-physics,
                    evaluate/cylinders-rnn, evaluate/cylinders-gru, evaluate/cylinders-lstm1, evaluate/cylinders-lstm3, evaluate/cylinders-lstm3+, evaluate/cylinders-physics]
      data: [simulate/cuboids, simulate/cylinders]
    params: {table: figure3, rows: [rnn-cube, gru-cube, lstm1-cube, lstm3-cube, lstm3+-cube, physics-cube, rnn, gru, lstm1, lstm3, lstm3+, physics], examples: 1}
  - name: report/figure4
    inputs:
      evaluations: [evaluate/mugs-lstm3, evaluate/mugs-lstm3+, evaluate/mugs-physics, evaluate/trashcans-lstm3, evaluate/trashcans-lstm3+, evaluate/trashcans-physics]
      data: [simulate/mugs, simulate/trashcans]
    params: {table: figure4, rows: [mugs, mugs+, mugs-physics, trashcans, trashcans+, trashcans-physics], examples: 1}
  - name: report/figure5
    inputs: {evaluations: [evaluate/trashcans-long-lstm3, evaluate/trashcans-long-lstm3+, evaluate/trashcans-long-physics, evaluate/trashcans-long-hybrid]}
    params: {table: figure5, rows: [lstm3, lstm3+, physics, hybrid]}
  - name: study/ablation          # beyond the report: one change at a time, same budget, 3 seeds each
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/cylinders-lstm3, evaluate/cylinders-lstm3-integrate, evaluate/cylinders-lstm3-heading, evaluate/cylinders-lstm3-standardise, evaluate/cylinders-lstm3-warmup, evaluate/cylinders-lstm3-rest, evaluate/cylinders-lstm3+, evaluate/cylinders-lstm3+-summed, evaluate/cylinders-lstm3+-integrated, evaluate/cylinders-lstm3+-free, evaluate/cylinders-lstm3+report-lr, evaluate/cylinders-lstm3+noise, evaluate/cylinders-lstm3-staircase, evaluate/cylinders-hybrid, evaluate/cylinders-hybrid-features, evaluate/cylinders-hybrid-free]}
    params:
      title: "Beyond the report: one change at a time (Cylinders, LSTM-3)"
      caption: >-
        Each row is the faithful LSTM-3 with one change (its row label), all at the same training
        budget, on the same test cylinders; lstm3+ has every change, and the rows after it take
        one back or add one more (docs/beyond-the-report.md). The hybrid rows are the hybrid
        (docs/hybrid.md), the same network fed the physics' change but predicting the whole
        change (hybrid_features), and the hybrid's weights rolled out without the rest rule
        (hybrid_free).
      rows: [faithful, +integrate_pose, +heading_frame, +standardise, +warmup, +rest_rule, lstm3+, lstm3+_summed, lstm3+_integrated, lstm3+_free, lstm3+_report_lr, lstm3+_noise, +staircase_lr, hybrid, hybrid_features, hybrid_free]
  - name: report/first_step      # beyond the report: one step from the model's fresh state against the carried one
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/cylinders-lstm3, evaluate/cylinders-lstm3-warmup, evaluate/cylinders-lstm3-heading, evaluate/cylinders-lstm3+, evaluate/cylinders-physics]}
    params: {table: first_step, rows: [faithful, +warmup, +heading_frame, lstm3+, physics]}
  - name: report/budget          # beyond the report: the faithful model's error against its training steps
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/cylinders-lstm3, evaluate/cylinders-lstm3-steps-5000, evaluate/cylinders-lstm3-steps-10000, evaluate/cylinders-lstm3-steps-20000]}
    params: {table: budget, rows: ["2500", "5000", "10000", "20000"]}
  - name: study/figure5_rise      # beyond the report: why Figure 5's lstm3+ curve still rises
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/trashcans-long-lstm3+, evaluate/trashcans-long-lstm3+-window-25, evaluate/trashcans-long-lstm3+-window-40, evaluate/trashcans-long-lstm3+-loose-rest, evaluate/trashcans-long-lstm3+-free, evaluate/trashcans-long-physics]}
    params:
      measure: curve
      title: "Beyond the report: why Figure 5's lstm3+ curve still rises (trashcans-long)"
      caption: >-
        Two explanations of lstm3+'s rise over Figure 5's last ten steps, tested on its data
        (trashcans-long, impulses of 2.9–3.9 m/s). Its recurrent state drifts past the 15
        transitions it was trained on: window_25 and window_40 are lstm3+ trained on windows of
        25 and 40 transitions, every other parameter its own. Its rollouts are stopped badly:
        loose_rest and no_rest are lstm3+'s own weights (the lstm3+ row) rolled out under a rest
        rule twice as loose (10 cm/s, 0.6 rad/s) and under none. physics, the fitted baseline,
        for reference. The paper's values stand beside the first row, our version of its model.
      rows: [lstm3+, window_25, window_40, loose_rest, no_rest, physics]
  - name: study/lr_schedule       # beyond the report: lstm3+ at five learning-rate schedules
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/cylinders-lstm3+report-lr, evaluate/cylinders-lstm3+-lr-1e-3-1e-4, evaluate/cylinders-lstm3+-lr-2e-3-1e-4, evaluate/cylinders-lstm3+, evaluate/cylinders-lstm3+-lr-4e-3-1e-4]}
    params:
      title: "Beyond the report: lstm3+'s learning-rate schedule (Cylinders)"
      caption: >-
        Each row is lstm3+ (every change of docs/beyond-the-report.md) trained with the exponential
        decay from the first learning rate of its label to the second over the same 2 500 steps,
        on the same cylinders; 1e-3-1e-5 is the report's schedule (squeezed into this budget) and
        3e-3-1e-4 is lstm3+'s own, chosen on the validation loss before this study was run.
      rows: [1e-3-1e-5, 1e-3-1e-4, 2e-3-1e-4, 3e-3-1e-4, 4e-3-1e-4]
  - name: study/hybrid            # beyond both: the hybrid beside lstm3+ and the physics on Table 2's mugs and trashcans
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/mugs-lstm3+, evaluate/mugs-physics, evaluate/mugs-hybrid, evaluate/trashcans-lstm3+, evaluate/trashcans-physics, evaluate/trashcans-hybrid]}
    params:
      title: "Beyond both: the hybrid beside lstm3+ and the physics (mugs and trashcans)"
      caption: >-
        The hybrid (docs/hybrid.md: the dataset's fitted physics advances each state, the network
        predicts the residual) beside its two parts on the two datasets where the physics baseline
        is the most accurate model of Table 2: lstm3+ (the learned model alone, 3 seeds) and the
        physics (the fitted friction alone, deterministic, one fit). Each row is named
        DATASET-MODEL; every model is the one Table 2 declares, at the same budget.
      rows: [mugs-lstm3+, mugs-physics, mugs-hybrid, trashcans-lstm3+, trashcans-physics, trashcans-hybrid]
  - name: study/hybrid_beta       # beyond both: the β-NLL loss on the hybrid (mugs)
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/mugs-hybrid, evaluate/mugs-hybrid-beta-half, evaluate/mugs-hybrid-beta-one, evaluate/mugs-physics]}
    params:
      title: "Beyond both: the β-NLL loss on the hybrid (mugs)"
      caption: >-
        The hybrid (docs/hybrid.md) on mugs, where its 25-step rollouts drift further than the
        physics alone, trained with the β-NLL loss: each term of the Gaussian negative
        log-likelihood weighted by σ^2β (the weight not differentiated), so that a large
        predicted variance no longer buys the mean out of fitting. hybrid is β = 0 (the plain
        likelihood, Table 2's model); every other choice, the budget and the seeds are the
        same. physics is the fitted friction alone, deterministic, one fit.
      rows: [hybrid, hybrid_beta_0.5, hybrid_beta_1, physics]
  - name: study/hybrid_window     # beyond both: longer training windows for the hybrid (mugs)
    only: [smoke, studies]
    inputs: {evaluations: [evaluate/mugs-hybrid-beta-half, evaluate/mugs-hybrid-window-25, evaluate/mugs-hybrid-window-40, evaluate/mugs-physics]}
    params:
      title: "Beyond both: longer training windows for the hybrid (mugs)"
      caption: >-
        The hybrid (docs/hybrid.md) on mugs with the β-NLL loss at β = 0.5, trained on windows of
        15 transitions (window_15: the β-NLL study's hybrid_beta_0.5), 25 and 40, while every
        rollout it is scored on runs 25 steps and more: with windows of 15 its recurrent state
        never went past 15 steps in training. Every other choice, the number of training steps
        and the seeds are the same; a longer window costs more per step. physics is the fitted
        friction alone, deterministic, one fit.
      rows: [window_15, window_25, window_40, physics]

profiles:
  # Seconds: tiny everything, for the tests.
  smoke:
    shapes: {points_per_object: 64, segments: 16}
    shapes/cylinders: {count: 8}
    shapes/mugs: {count: 6}
    shapes/trashcans: {count: 6}
    simulate: {simulations: 40, plot_trajectories: 4}
    train: {seeds: 1, points: 32, encoder: [16, 16, 32], head: [16, 9], hidden: 16, batch: 8, windows_per_cloud: 2, steps: 6, val_every: 3, val_windows: 8, checkpoint_every: 3}
    evaluate: {max_trajectories: 8, qualitative: 2, final_max_steps: 30, batch: 8}
    anomaly: {max_per_class: 8, batch: 8}
    baseline: {fit_simulations: 20, fit_horizon: 10, fit_rounds: 1}
  # Minutes: CI (under 15 minutes on two cores).
  ci:
    shapes: {points_per_object: 256}
    shapes/cylinders: {count: 40}
    simulate: {simulations: 600}
    train: {points: 128, encoder: [64, 64, 64, 128, 256], head: [256, 128, 32, 9], batch: 32, windows_per_cloud: 4, steps: 150, val_every: 50, val_windows: 128}
    evaluate: {max_trajectories: 200, qualitative: 4}
    anomaly: {max_per_class: 200}
  # A laptop, within the hour: the report's models of Tables 1–4 and Figure 5, lstm3+ and the
  # physics, each trained once (one seed: 17 trainings from an empty store), and Figure 3 for the
  # cylinder; the replicates, the cube's models, the hybrid and every claim tested over seeds are
  # the `studies` profile's.
  default:
    train: {seeds: 1}
  # The default's models with their replicates (3 seeds wherever a table shows mean ± sd, as the
  # stages declare), every ordering tested by Welch's test over them, and the studies of
  # docs/beyond-the-report.md the tables do not need (stages marked `only: [smoke, studies]`):
  # `pipeline run all --profile studies --reports reports/studies`.
  studies: {}
  # The report's scale: full widths and 1024 points, every window its own encoder pass.
  paper:
    train: {points: 1024, windows_per_cloud: 1, steps: 50000, lr_end: 1.0e-5, val_every: 1000}

# What `pipeline check --profile P` verifies. Cells are `STAGE ROW COLUMN` of the regenerated tables.
# Values are chosen from what each profile's scale can reach (far fewer training steps than the
# report's ~3 million); orderings are the report's claims.
expectations:
  ci:
    - {cell: report/table1 lstm3 single_15_pos_cm, max: 40, note: "a trained one-step predictor (an untrained one is off by metres)"}
    - {cell: report/table1 lstm3 single_25_pos_cm, max: 30}
    - {cell: report/table1 lstm3 multi_25_pos_cm, max: 500}
    # The report's claims, over 3 seeds. At 150 steps the first two are not resolved (p = 0.06 and
    # 0.09 when measured), so they are printed without failing the check.
    - {order: [report/table1 lstm3 multi_25_pos_cm, report/table1 gru multi_25_pos_cm], required: false, note: "the report: LSTM-3 beats GRU"}
    - {order: [report/table1 lstm3 multi_25_pos_cm, report/table1 rnn multi_25_pos_cm], required: false, note: "the report: LSTM-3 beats the basic RNN"}
    - {order: [report/table3 lstm3 final_pos_cm, report/table3 mlp final_pos_cm], note: "the report: memory helps"}
  default:
    # One seed per model: the accuracy bars are printed, not required (the same bars over three
    # seeds are `studies`' claims); the record itself guards against regressions bit for bit
    # (`check --strict`).
    - {cell: report/table1 lstm3+ multi_25_pos_cm, max: 4.50, note: "lstm3+ at most the paper on Cylinders", required: false}
    - {cell: report/table2 mugs+ multi_25_pos_cm, max: 7.94, note: "lstm3+ within 1.5x the paper on mugs", required: false}
    - {cell: report/table2 trashcans+ multi_25_pos_cm, max: 9.92, note: "lstm3+ within 1.5x the paper on trashcans", required: false}
    - {cell: report/table2 combined+ multi_25_pos_cm, max: 7.17, note: "lstm3+ within 1.5x the paper on combined", required: false}
    - {cell: report/figure5 lstm3 step_40_over_30_pos, max: 1.15, required: false, note: "Figure 5 levels out (the faithful model)"}
    - {cell: report/figure5 lstm3+ step_40_over_30_pos, max: 1.15, required: false, note: "Figure 5 levels out (lstm3+)"}
    - {cell: report/table1 lstm3+ stop_omega_rad_s, max: 0.05, note: "the issue's bar: below 0.05 rad/s at step 40", required: false}
    - {cell: report/table1 lstm3+ stop_speed_cm_s, max: 1, note: "the issue's bar: below 1 cm/s at step 40", required: false}
  studies:
    # The accuracy bars over three seeds.
    - {cell: report/table1 lstm3+ multi_25_pos_cm, max: 4.50, note: "lstm3+ at most the paper on Cylinders"}
    - {cell: report/table2 mugs+ multi_25_pos_cm, max: 7.94, note: "lstm3+ within 1.5x the paper on mugs"}
    - {cell: report/table2 trashcans+ multi_25_pos_cm, max: 9.92, note: "lstm3+ within 1.5x the paper on trashcans"}
    - {cell: report/table2 combined+ multi_25_pos_cm, max: 7.17, note: "lstm3+ within 1.5x the paper on combined"}
    - {cell: report/figure5 lstm3 step_40_over_30_pos, max: 1.15, required: false, note: "Figure 5 levels out (the faithful model)"}
    - {cell: report/figure5 lstm3+ step_40_over_30_pos, max: 1.15, required: false, note: "Figure 5 levels out (lstm3+)"}
    - {cell: report/table1 lstm3+ stop_omega_rad_s, max: 0.05, note: "the issue's bar: below 0.05 rad/s at step 40"}
    - {cell: report/table1 lstm3+ stop_speed_cm_s, max: 1, note: "the issue's bar: below 1 cm/s at step 40"}
    # Every ordering of Tables 1 and 3 the report claims, by Welch's test over the 3 seeds. The ones
    # this scale does not resolve are printed without failing (p as measured).
    - {order: [report/table1 lstm3 multi_25_pos_cm, report/table1 lstm1 multi_25_pos_cm], required: false, note: "LSTM-3 beats LSTM-1"}
    - {order: [report/table1 lstm3 multi_25_pos_cm, report/table1 gru multi_25_pos_cm], required: false, note: "LSTM-3 beats GRU"}
    - {order: [report/table1 lstm3 multi_25_pos_cm, report/table1 rnn multi_25_pos_cm], required: false, note: "LSTM-3 beats the basic RNN"}
    - {order: [report/table1 lstm1 multi_25_pos_cm, report/table1 gru multi_25_pos_cm], required: false, note: "LSTM-1 beats GRU"}
    - {order: [report/table1 gru multi_25_pos_cm, report/table1 rnn multi_25_pos_cm], required: false, note: "GRU beats the basic RNN"}
    - {order: [report/table1 lstm3 single_25_pos_cm, report/table1 lstm1 single_25_pos_cm], required: false, note: "one step ahead, LSTM-3 beats LSTM-1"}
    - {order: [report/table1 lstm3 single_25_pos_cm, report/table1 gru single_25_pos_cm], required: false, note: "one step ahead, LSTM-3 beats GRU"}
    - {order: [report/table1 lstm3 single_25_pos_cm, report/table1 rnn single_25_pos_cm], required: false, note: "one step ahead, LSTM-3 beats the basic RNN"}
    - {order: [report/table1 lstm1 single_25_pos_cm, report/table1 gru single_25_pos_cm], required: false, note: "one step ahead, LSTM-1 beats GRU"}
    - {order: [report/table1 gru single_25_pos_cm, report/table1 rnn single_25_pos_cm], required: false, note: "one step ahead, GRU beats the basic RNN"}
    - {order: [report/table3 lstm3 final_pos_cm, report/table3 mlp final_pos_cm], note: "memory helps"}
    - {order: [report/table3 mlp final_pos_cm, report/table3 no_rnn final_pos_cm], required: false, note: "the MLP beats regressing the rest pose"}
    - {order: [report/table3 lstm3 final_pos_cm, report/table3 no_rnn final_pos_cm], required: false, note: "stepping beats regressing the rest pose"}
    - {order: [report/table3 lstm3+ final_pos_cm, report/table3 mlp+ final_pos_cm], note: "trained alike, memory helps"}
    - {order: [report/table3 mlp+ final_pos_cm, report/table3 no_rnn+ final_pos_cm], required: false, note: "trained alike, the MLP beats regressing the rest pose (means in the report's order)"}
    - {order: [report/table3 lstm3+ final_pos_cm, report/table3 no_rnn+ final_pos_cm], note: "trained alike, stepping beats regressing the rest pose"}
    - {order: [report/table1 lstm3+ multi_25_pos_cm, report/table1 lstm3 multi_25_pos_cm], note: "lstm3+ beats the faithful LSTM-3"}
    # Beyond both: the hybrid against each of its parts (docs/hybrid.md).
    - {order: [report/table1 hybrid multi_25_pos_cm, report/table1 physics multi_25_pos_cm], required: false, note: "the hybrid beats the physics (table1 cylinders)"}
    - {order: [report/table1 hybrid multi_25_pos_cm, report/table1 lstm3+ multi_25_pos_cm], required: false, note: "the hybrid beats lstm3+ (table1 cylinders)"}
    - {order: [report/table1 hybrid multi_25_rot_deg, report/table1 physics multi_25_rot_deg], required: false, note: "the hybrid beats the physics (table1 cylinders)"}
    - {order: [report/table1 hybrid multi_25_rot_deg, report/table1 lstm3+ multi_25_rot_deg], required: false, note: "the hybrid beats lstm3+ (table1 cylinders)"}
    - {order: [report/table2 mugs-hybrid multi_25_pos_cm, report/table2 mugs-physics multi_25_pos_cm], required: false, note: "the hybrid beats the physics (table2 mugs)"}
    - {order: [report/table2 mugs-hybrid multi_25_pos_cm, report/table2 mugs+ multi_25_pos_cm], required: false, note: "the hybrid beats lstm3+ (table2 mugs)"}
    - {order: [report/table2 mugs-hybrid multi_25_rot_deg, report/table2 mugs-physics multi_25_rot_deg], required: false, note: "the hybrid beats the physics (table2 mugs)"}
    - {order: [report/table2 mugs-hybrid multi_25_rot_deg, report/table2 mugs+ multi_25_rot_deg], required: false, note: "the hybrid beats lstm3+ (table2 mugs)"}
    - {order: [report/table2 trashcans-hybrid multi_25_pos_cm, report/table2 trashcans-physics multi_25_pos_cm], required: false, note: "the hybrid beats the physics (table2 trashcans)"}
    - {order: [report/table2 trashcans-hybrid multi_25_pos_cm, report/table2 trashcans+ multi_25_pos_cm], required: false, note: "the hybrid beats lstm3+ (table2 trashcans)"}
    - {order: [report/table2 trashcans-hybrid multi_25_rot_deg, report/table2 trashcans-physics multi_25_rot_deg], required: false, note: "the hybrid beats the physics (table2 trashcans)"}
    - {order: [report/table2 trashcans-hybrid multi_25_rot_deg, report/table2 trashcans+ multi_25_rot_deg], required: false, note: "the hybrid beats lstm3+ (table2 trashcans)"}
    - {order: [report/table2 combined-hybrid multi_25_pos_cm, report/table2 combined-physics multi_25_pos_cm], required: false, note: "the hybrid beats the physics (table2 combined)"}
    - {order: [report/table2 combined-hybrid multi_25_pos_cm, report/table2 combined+ multi_25_pos_cm], required: false, note: "the hybrid beats lstm3+ (table2 combined)"}
    - {order: [report/table2 combined-hybrid multi_25_rot_deg, report/table2 combined-physics multi_25_rot_deg], required: false, note: "the hybrid beats the physics (table2 combined)"}
    - {order: [report/table2 combined-hybrid multi_25_rot_deg, report/table2 combined+ multi_25_rot_deg], required: false, note: "the hybrid beats lstm3+ (table2 combined)"}
    - {order: [report/table3 hybrid final_pos_cm, report/table3 physics final_pos_cm], required: false, note: "the hybrid beats the physics (Table 3)"}
    - {order: [report/table3 hybrid final_pos_cm, report/table3 lstm3+ final_pos_cm], required: false, note: "the hybrid beats lstm3+ (Table 3)"}
    - {order: [report/table3 hybrid final_rot_deg, report/table3 physics final_rot_deg], required: false, note: "the hybrid beats the physics (Table 3)"}
    - {order: [report/table3 hybrid final_rot_deg, report/table3 lstm3+ final_rot_deg], required: false, note: "the hybrid beats lstm3+ (Table 3)"}
    - {order: [report/figure5 hybrid step_40_pos_cm, report/figure5 physics step_40_pos_cm], required: false, note: "the hybrid beats the physics (Figure 5)"}
    - {order: [report/figure5 hybrid step_40_pos_cm, report/figure5 lstm3+ step_40_pos_cm], required: false, note: "the hybrid beats lstm3+ (Figure 5)"}
    - {order: [report/figure5 hybrid step_40_rot_deg, report/figure5 physics step_40_rot_deg], required: false, note: "the hybrid beats the physics (Figure 5)"}
    - {order: [report/figure5 hybrid step_40_rot_deg, report/figure5 lstm3+ step_40_rot_deg], required: false, note: "the hybrid beats lstm3+ (Figure 5)"}
    - {order: [report/table4 physics_all auc, report/table4 hybrid_all auc], required: false, note: "the hybrid separates real from perturbed better than the physics"}
    - {cell: report/table4 hybrid_all balanced_accuracy_pct, min: 88.6, required: false, note: "the hybrid classifies at least as well as the paper's LSTM-3"}
    # The ablation (reports/studies/ablation/ablation.md): each change against the faithful model, and the
    # variant against each change left out.
    - {order: [study/ablation +integrate_pose multi_25_pos_cm, study/ablation faithful multi_25_pos_cm], required: false, note: "pose from velocities helps"}
    - {order: [study/ablation +heading_frame multi_25_pos_cm, study/ablation faithful multi_25_pos_cm], required: false, note: "the heading frame helps"}
    - {order: [study/ablation +standardise multi_25_pos_cm, study/ablation faithful multi_25_pos_cm], required: false, note: "per-dimension units help"}
    - {order: [study/ablation +warmup multi_25_pos_cm, study/ablation faithful multi_25_pos_cm], required: false, note: "a warm start helps"}
    - {order: [study/ablation lstm3+ multi_25_rot_deg, study/ablation lstm3+_integrated multi_25_rot_deg], required: false, note: "yaw summed, not integrated, is better"}
    - {order: [study/ablation lstm3+ multi_25_pos_cm, study/ablation lstm3+_free multi_25_pos_cm], required: false, note: "the rest rule helps position"}
    - {order: [study/ablation hybrid multi_25_pos_cm, study/ablation hybrid_features multi_25_pos_cm], required: false, note: "the residual beats the physics as a feature only"}
    - {order: [study/ablation hybrid multi_25_pos_cm, study/ablation hybrid_free multi_25_pos_cm], required: false, note: "the rest rule helps the hybrid's position"}
    - {order: [study/ablation lstm3+ stop_speed_cm_s, study/ablation lstm3+_free stop_speed_cm_s], required: false, note: "the rest rule stops rollouts"}
    - {order: [study/ablation lstm3+ multi_25_pos_cm, study/ablation lstm3+_report_lr multi_25_pos_cm], note: "the tuned learning rate helps"}
    - {order: [study/ablation lstm3+ multi_25_pos_cm, study/ablation lstm3+_noise multi_25_pos_cm], required: false, note: "input noise costs position"}
    - {order: [study/ablation lstm3+_noise stop_speed_cm_s, study/ablation lstm3+ stop_speed_cm_s], required: false, note: "input noise stops rollouts sooner"}
    - {order: [study/ablation +rest_rule stop_speed_cm_s, study/ablation faithful stop_speed_cm_s], required: false, note: "the rest rule stops the faithful model's rollouts"}
    - {cell: study/ablation +rest_rule stop_speed_cm_s, max: 1, required: false, note: "the issue's bar: below 1 cm/s at step 40"}
    # Why Figure 5 rises (reports/studies/figure5_rise/figure5_rise.md): the two explanations tested.
    - {order: [study/figure5_rise window_40 step_40_over_30_pos, study/figure5_rise lstm3+ step_40_over_30_pos], required: false, note: "training on windows as long as the rollout levels the curve"}
    - {order: [study/figure5_rise window_25 step_40_over_30_pos, study/figure5_rise lstm3+ step_40_over_30_pos], required: false, note: "training on longer windows levels the curve"}
    - {order: [study/figure5_rise lstm3+ step_40_over_30_pos, study/figure5_rise no_rest step_40_over_30_pos], required: false, note: "the rest rule keeps the curve flatter"}
    - {order: [study/figure5_rise lstm3+ step_40_over_30_pos, study/figure5_rise loose_rest step_40_over_30_pos], required: false, note: "a tighter rest rule keeps the curve flatter"}
    - {order: [study/figure5_rise lstm3+ step_40_pos_cm, study/figure5_rise no_rest step_40_pos_cm], required: false, note: "the rest rule lowers the error at step 40"}
    # The learning-rate study (reports/studies/lr_schedule/lr_schedule.md): is lstm3+'s schedule the best of the five?
    - {order: [study/lr_schedule 3e-3-1e-4 multi_25_pos_cm, study/lr_schedule 1e-3-1e-5 multi_25_pos_cm], required: false, note: "lstm3+'s schedule beats the report's"}
    - {order: [study/lr_schedule 1e-3-1e-4 multi_25_pos_cm, study/lr_schedule 1e-3-1e-5 multi_25_pos_cm], required: false, note: "ending the decay at 1e-4, not the report's 1e-5, helps"}
    - {order: [study/lr_schedule 3e-3-1e-4 multi_25_pos_cm, study/lr_schedule 1e-3-1e-4 multi_25_pos_cm], required: false, note: "starting at 3e-3 beats 1e-3"}
    - {order: [study/lr_schedule 3e-3-1e-4 multi_25_pos_cm, study/lr_schedule 2e-3-1e-4 multi_25_pos_cm], required: false, note: "starting at 3e-3 beats 2e-3"}
    - {order: [study/lr_schedule 3e-3-1e-4 multi_25_pos_cm, study/lr_schedule 4e-3-1e-4 multi_25_pos_cm], required: false, note: "starting at 3e-3 beats 4e-3"}
    - {order: [study/lr_schedule 3e-3-1e-4 multi_25_rot_deg, study/lr_schedule 1e-3-1e-5 multi_25_rot_deg], required: false, note: "lstm3+'s schedule beats the report's on rotation"}
    # The β-NLL study (reports/studies/hybrid_beta/hybrid_beta.md).
    - {order: [study/hybrid_beta hybrid_beta_0.5 multi_25_pos_cm, study/hybrid_beta hybrid multi_25_pos_cm], required: false, note: "β = 0.5 lowers the hybrid's drift (position)"}
    - {order: [study/hybrid_beta hybrid_beta_0.5 multi_25_rot_deg, study/hybrid_beta hybrid multi_25_rot_deg], required: false, note: "β = 0.5 lowers the hybrid's drift (rotation)"}
    - {order: [study/hybrid_beta hybrid_beta_1 multi_25_pos_cm, study/hybrid_beta hybrid multi_25_pos_cm], required: false, note: "β = 1 lowers the hybrid's drift (position)"}
    - {order: [study/hybrid_beta hybrid single_25_pos_cm, study/hybrid_beta hybrid_beta_1 single_25_pos_cm], required: false, note: "β = 1 costs the one-step error"}
    - {order: [study/hybrid_beta hybrid_beta_0.5 multi_25_pos_cm, study/hybrid_beta physics multi_25_pos_cm], required: false, note: "with β = 0.5 the hybrid beats the physics on mugs (position)"}
    # The window study (reports/studies/hybrid_window/hybrid_window.md).
    - {order: [study/hybrid_window window_25 multi_25_pos_cm, study/hybrid_window window_15 multi_25_pos_cm], required: false, note: "windows of 25 lower the hybrid's drift (position)"}
    - {order: [study/hybrid_window window_40 multi_25_pos_cm, study/hybrid_window window_15 multi_25_pos_cm], required: false, note: "windows of 40 lower the hybrid's drift (position)"}
    - {order: [study/hybrid_window window_40 multi_25_rot_deg, study/hybrid_window window_15 multi_25_rot_deg], required: false, note: "windows of 40 lower the hybrid's drift (rotation)"}
    - {order: [study/hybrid_window window_40 multi_25_pos_cm, study/hybrid_window window_25 multi_25_pos_cm], required: false, note: "windows of 40 beat windows of 25 (position)"}
    - {order: [study/hybrid_window window_40 multi_25_pos_cm, study/hybrid_window physics multi_25_pos_cm], required: false, note: "with windows of 40 the hybrid beats the physics on mugs (position)"}
    # The hybrid study (reports/studies/hybrid/hybrid.md): below both its parts on the physics' best datasets?
    - {order: [study/hybrid mugs-hybrid multi_25_pos_cm, study/hybrid mugs-physics multi_25_pos_cm], required: false, note: "the hybrid beats the physics on mugs (position)"}
    - {order: [study/hybrid mugs-hybrid multi_25_pos_cm, study/hybrid mugs-lstm3+ multi_25_pos_cm], required: false, note: "the hybrid beats lstm3+ on mugs (position)"}
    - {order: [study/hybrid mugs-hybrid multi_25_rot_deg, study/hybrid mugs-physics multi_25_rot_deg], required: false, note: "the hybrid beats the physics on mugs (rotation)"}
    - {order: [study/hybrid mugs-hybrid multi_25_rot_deg, study/hybrid mugs-lstm3+ multi_25_rot_deg], required: false, note: "the hybrid beats lstm3+ on mugs (rotation)"}
    - {order: [study/hybrid trashcans-hybrid multi_25_pos_cm, study/hybrid trashcans-physics multi_25_pos_cm], required: false, note: "the hybrid beats the physics on trashcans (position)"}
    - {order: [study/hybrid trashcans-hybrid multi_25_pos_cm, study/hybrid trashcans-lstm3+ multi_25_pos_cm], required: false, note: "the hybrid beats lstm3+ on trashcans (position)"}
    - {order: [study/hybrid trashcans-hybrid multi_25_rot_deg, study/hybrid trashcans-physics multi_25_rot_deg], required: false, note: "the hybrid beats the physics on trashcans (rotation)"}
    - {order: [study/hybrid trashcans-hybrid multi_25_rot_deg, study/hybrid trashcans-lstm3+ multi_25_rot_deg], required: false, note: "the hybrid beats lstm3+ on trashcans (rotation)"}
