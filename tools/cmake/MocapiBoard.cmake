# Placeholder until the board loader lands (issue: ARM from day one).
set(MOCAPI_BOARD_CPU_FLAGS "")
