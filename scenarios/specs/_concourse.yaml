# Shared layout of the PETS-2006-like railway concourse and its four cameras.
# World frame: metres, z up; the origin lies where PETS 2006 put its ground-plane
# origin, so that luggage locations compare with Table 1 of the left-luggage paper.
duration: 120
tick_hz: 25
canonical_seed: 0
environment:
  name: concourse
  floor: {x_min: -12, y_min: -10, x_max: 12, y_max: 10, tile_m: 0.6,
          colors: [[186, 178, 166], [148, 142, 134]]}
  wall_height: 4.5
  wall_color: [208, 202, 190]
  props:
    - {kind: pillar, center: [3.5, 1.5], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: pillar, center: [-5.0, -1.0], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: pillar, center: [-2.0, 7.0], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: pillar, center: [6.0, 6.0], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: bench, center: [-3.0, -4.5], size: [2.0, 0.5, 0.45], color: [92, 70, 52]}
    - {kind: bench, center: [1.5, 4.5], size: [2.0, 0.5, 0.45], yaw_deg: 90, color: [92, 70, 52]}
    - {kind: kiosk, center: [-8.0, 7.5], size: [1.0, 0.6, 1.8], color: [60, 80, 140]}
    - {kind: kiosk, center: [8.5, 8.0], size: [2.4, 1.2, 2.4], color: [150, 52, 48]}
# Scene dressing (opt-in with `scene: {dressing: pets}`, as in pets-busy): a glass screen
# and a balustrade (glass hides nothing in the truth), hanging signs, bins and ticket
# machines, placed off the scripted PETS paths (see sim/props.py).
scene:
  dressings:
    pets:
      - {kind: glass_panel, center: [-3.5, 4.8], size: [3.0, 0.06, 2.2], color: [120, 124, 130]}
      - {kind: balustrade, center: [-8.25, 3.2], size: [3.5, 0.08, 1.05], color: [150, 152, 158]}
      - {kind: sign, center: [-1.0, 2.5], size: [0.06, 1.8, 0.45], yaw_deg: -45, elevation: 2.6,
         color: [24, 50, 120], solid: false}
      - {kind: sign, center: [-6.0, 5.5], size: [0.06, 1.5, 0.4], yaw_deg: -45, elevation: 2.4,
         color: [200, 160, 20], solid: false}
      - {kind: bin, center: [2.0, -3.4], size: [0.45, 0.45, 0.85], color: [60, 66, 70]}
      - {kind: bin, center: [-4.5, 2.5], size: [0.45, 0.45, 0.85], color: [60, 66, 70]}
      - {kind: ticket_machine, center: [-11.55, 5.0], size: [0.6, 0.9, 1.75], color: [178, 40, 36]}
      - {kind: ticket_machine, center: [-11.55, 6.2], size: [0.6, 0.9, 1.75], color: [178, 40, 36]}
lighting:
  direction: [-0.35, 0.45, -1.0]
  intensity: 2.4
  ambient: 0.3
  shadow_strength: 0.45
  shadow_blur_px: 5
sensors:
  # Four synchronised, calibrated cameras like PETS 2006's, all 720x576 at 25 fps.
  # cam3 comes first: it is the left-luggage paper's camera and the default wherever one
  # camera is used (the first camera of a spec: the video pipeline's ground camera, the
  # scene-event truth, streaming); its parameters and rendered bytes are those of the
  # one-camera concourse. Bearings are from the luggage area near (0.3, -0.5).
  cameras:
    # Like PETS camera 3: elevated, looking across the concourse at the luggage area
    # (south-east, 9.3 m away, 5.5 m up).
    - name: cam3
      width: 720
      height: 576
      fps: 25
      fx: 900
      fy: 900
      position: [7.0, -7.0, 5.5]
      look_at: [-1.0, 1.5, 0.0]
      noise_sigma: 2.5
      jpeg_quality: 85
    # Like PETS camera 1: high on the west side, looking along the concourse
    # (west-south-west, 12.6 m away, 7 m up; wider lens).
    - name: cam1
      width: 720
      height: 576
      fps: 25
      fx: 720
      fy: 720
      position: [-11.0, -6.0, 7.0]
      look_at: [0.5, 0.0, 0.0]
      noise_sigma: 2.5
      jpeg_quality: 85
    # Like PETS camera 2: high on the opposite (north) side (9.9 m away, 7.5 m up).
    - name: cam2
      width: 720
      height: 576
      fps: 25
      fx: 720
      fy: 720
      position: [1.5, 9.3, 7.5]
      look_at: [0.0, -1.5, 0.0]
      noise_sigma: 2.5
      jpeg_quality: 85
    # Like PETS camera 4: close and low, south of the luggage area (5.1 m away,
    # 2.6 m up; wide lens).
    - name: cam4
      width: 720
      height: 576
      fps: 25
      fx: 560
      fy: 560
      position: [-0.8, -5.5, 2.6]
      look_at: [0.4, -0.2, 0.3]
      noise_sigma: 2.5
      jpeg_quality: 85
jitter: {position_m: 0.15, time_s: 0.6, speed_frac: 0.05}
