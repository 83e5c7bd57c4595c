# SPDX-License-Identifier: MIT
# ground_station/: see DESIGN.md for what belongs here. Components are added with skyobs_add_library()
# as their issues land; the folder has none yet.
