# faults.test: the single node, the /clock source (stamps from simulated time 0), with
# a schedule: rotor/2 at half efficiency from 0.5 s for 0.5 s, and the GNSS on so that
# a sensor fault can be asked for.
publish_clock: true
start_paused: true  # the test unpauses it once it listens
gnss: {enabled: true, rate: 10.0}
faults:
  - {at: 0.5, target: rotor/2, type: efficiency, value: 0.5, duration: 0.5}
