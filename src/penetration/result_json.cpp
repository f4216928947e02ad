// The record of one forward solve (result_json.hpp).
#include "soilpen/penetration/result_json.hpp"

namespace soilpen {

nlohmann::ordered_json law_record(const SoilLaw& soil_law) {
  const ResistanceLaw& law = soil_law.law;
  return nlohmann::ordered_json{{"static_Pa", law.static_Pa},
                                {"inertial_B", law.inertial_B},
                                {"linear_Pa_s_per_m", law.linear_Pa_s_per_m},
                                {"density_kg_m3", law.density_kg_m3},
                                {"source", soil_law.from_override ? "override" : "derived"}};
}

nlohmann::ordered_json simulate_record(const TrajectoryResult& r, const TrajectoryOptions& options,
                                       const nlohmann::ordered_json& law, const std::string& soil,
                                       const std::string& imitator) {
  nlohmann::ordered_json record{{"depth_m", r.depth_m},
                                {"path_m", r.path_m},
                                {"time_s", r.time_s},
                                {"impact_velocity_mps", r.impact_velocity_mps},
                                {"impact_angle_deg", r.impact_angle_deg},
                                {"impact_energy_J", r.impact_energy_J},
                                {"soil_work_J", r.soil_work_J},
                                {"gravity_work_J", r.gravity_work_J},
                                {"final_velocity_mps", r.final_velocity_mps},
                                {"final_kinetic_energy_J", r.final_kinetic_energy_J},
                                {"energy_balance_rel_error", r.energy_balance_rel_error},
                                {"peak_force_N", r.peak_force_N},
                                {"peak_force_filtered_N", r.peak_force_filtered_N},
                                {"stop_reason", to_string(r.stop_reason)},
                                {"stop_velocity_mps", options.stop_velocity_mps},
                                {"t_max_s", options.t_max_s},
                                {"steps", r.steps},
                                {"law", law},
                                {"soil", soil},
                                {"imitator", imitator}};
  // "cap" true with the cap's outputs, or "cap" false and no cap keys at all (no [cap]
  // table, or the cap switched off).
  record["cap"] = r.cap.has_value();
  if (!r.cap) return record;
  const CapResult& c = *r.cap;
  record["cap_energy_J"] = c.energy_J;
  record["cap_energy_fraction"] = c.energy_fraction;
  record["cap_crush_m"] = c.crush_m;
  record["cap_crush_complete_at_depth_m"] = c.crush_complete_at_depth_m;
  record["stud_displacement_m"] = c.stud_displacement_m;
  record["stud_velocity_mps"] = c.stud_velocity_mps;
  record["cap_peak_face_force_N"] = c.peak_face_force_N;
  record["criterion_energy_J"] = c.criterion_energy_J;
  record["energy_threshold_J"] = c.energy_threshold_J;
  record["margin_J"] = c.margin_J;
  record["initiated"] = c.initiated;
  record["criterion"] = to_string(c.criterion);
  record["stud_reached_capsule"] = c.stud_reached_capsule;
  return record;
}

}  // namespace soilpen
