# faults.test: a swarm of two (uav0, uav1) whose second vehicle has a schedule of its
# own (overrides/uav1/faults): rotor/3 off from 0.2 s, until cleared.
overrides:
  uav1:
    faults:
      - {at: 0.2, target: rotor/3, type: 'off'}
