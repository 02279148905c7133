# Diagnosis of one analysis window.
std_msgs/Header header          # stamp = end of the analysed window
string machine_id               # stable id of the machine (hardware_id in /diagnostics)
string bearing                  # bearing preset or geometry used, e.g. "jis6306"
float64 window_s                # analysed window length (s)
float64 shaft_hz                # shaft speed (Hz)
float64 vc_hz                   # varying-compliance frequency Nb * f_cage (Hz)
string motion_type              # "period-1", "period-<k>", "quasi-periodic", "chaotic", "" if unknown
FaultHypothesis[] hypotheses    # most likely first; empty = healthy
SpectralPeak[] peaks            # labelled peaks, strongest first
# Overall levels (ISO 20816-1/-3, API 670), appended fields; NaN = not measured
float64 velocity_band_low_hz             # band of the velocity r.m.s. (Hz), e.g. 10
float64 velocity_band_high_hz            # (Hz), e.g. 1000
float64 velocity_rms_m_s                 # velocity r.m.s. in the band, worst channel (m/s)
string iso20816_zone                     # "A", "B", "C", "D" of the worst channel; "" if unknown
string iso20816_machine_group            # "group1" (> 300 kW) or "group2" (15-300 kW)
string iso20816_foundation               # "rigid" or "flexible"
string iso20816_channel                  # worst channel (largest velocity r.m.s.)
string[] level_channels                  # channel of each entry of the arrays below
float64[] channel_velocity_rms_m_s       # velocity r.m.s. in the band (m/s)
float64[] channel_displacement_pp_m      # displacement peak-to-peak (m), NaN if not a probe
float64[] channel_acceleration_rms_m_s2  # acceleration r.m.s. (m/s^2)
float64[] channel_acceleration_peak_m_s2 # acceleration peak (m/s^2)
float64[] channel_crest_factor           # crest factor of the acceleration (-)
float64[] channel_kurtosis               # kurtosis of the acceleration (-, 3 = Gaussian)
string shaft_displacement_zone           # ISO 7919-3 zone of the largest displacement p-p at
                                         # shaft_hz ("" without displacement records)
