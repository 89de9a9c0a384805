# The first 30 days of the minimum-time Earth-Mars transfer flown by the flexible paper sail
# (issue 26 item 4; docs/mission.md, "The flexible sail on the transfer"). The cone-angle profile
# is the optimal one for this sail's own characteristic acceleration (0.2732 mm/s^2: its SRP
# force facing the Sun at 1 AU, 0.1067 N, over its mass, 390.5 kg), written by
#   sail_transfer --sail-accel 0.27322 --from 1 --to 1.5237 \
#     --profile scenarios/configs/profiles/earth_mars_paper_sail.csv
# (1006.3 days, 11.78 rad). The command is updated hourly; the sail starts on it.
name: transfer_arc
model:
  sail: ../../fem_export/sails/paper_150m.yaml   # exported on demand, cached by content hash
  export_modes: 100
  modes: 20
controllers: [attitude, av1, av2]
control:
  rate_hz: 1
orbit:
  a_AU: 1.0          # circular, in the ecliptic (x-y plane of I), departing from +x
steering:
  law: table
  table: profiles/earth_mars_paper_sail.csv   # time_s, cone_deg (in-plane, towards the motion)
  update_interval_s: 3600
simulation:
  duration_s: 2592000   # 30 days
output:
  interval_s: 600
  states: false
