# One fault hypothesis with the evidence that supports it.
string fault_type        # e.g. "unbalance", "excessive_clearance", "inner_race_waviness",
                         # "outer_race_waviness", "ball_waviness", "inner_race_defect",
                         # "outer_race_defect", "ball_defect", "fluid_film_whirl"
float32 confidence       # 0..1
float32 severity         # 0..1 (0 incipient, 1 severe), relative scale documented in the README
string evidence          # human-readable: the peaks and indicators supporting it
# Fault size from the model fit (issue 16, docs/classification.md "Fault size"); appended
# fields. size_parameter is "" and the numbers NaN when the hypothesis was not fitted.
string size_parameter    # the simulator's own parameter, e.g. "inner_waviness_pmax_m"
string size_unit         # SI unit of the three values below, e.g. "m"
float64 size_value       # best estimate (size_unit)
float64 size_low         # lower end of the 90 % interval (size_unit)
float64 size_high        # upper end of the 90 % interval (size_unit)
float64 misfit           # normalised misfit of the best fit (1 = within the line-level accuracy)
string size_note         # why it was not fitted, or the stamp/age of the fit it comes from
