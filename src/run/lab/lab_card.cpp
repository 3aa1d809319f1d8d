// The material card of `dembond lab` (include/dembond/lab_card.hpp, docs/lab.md §6).
#include "dembond/lab_card.hpp"

#include <cmath>
#include <map>
#include <string>

#include "dembond/lab.hpp"

namespace dembond::lab {

namespace {

double value(const nlohmann::json& j, const char* key) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return NAN;
    return j[key].get<double>();
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// One seed's properties, NaN where unmeasured.
std::map<std::string, double> seed_properties(const SuiteSeed& s) {
    std::map<std::string, double> p;
    p["ucs"] = value(s.ucs, "ucs");
    p["E50"] = value(s.ucs, "E50");
    p["nu"] = value(s.ucs, "nu");
    p["crack_initiation_stress"] = value(s.ucs, "crack_initiation_stress");
    p["crack_damage_stress"] = value(s.ucs, "crack_damage_stress");
    p["tensile_strength"] = value(s.tension, "tensile_strength");
    p["brazilian_tensile_strength"] = value(s.brazilian, "tensile_strength");
    // the periodic cell at a confining stress of 0, and the peaks of the sweep
    double periodic_ucs = NAN, periodic_E50 = NAN, periodic_nu = NAN;
    std::vector<double> s3, s1;
    if (s.biaxial.is_object() && s.biaxial.contains("tests"))
        for (const nlohmann::json& t : s.biaxial["tests"]) {
            const double c = value(t, "confining_stress"), q = value(t, "peak_deviator");
            if (!std::isfinite(c) || !std::isfinite(q)) continue;
            if (c == 0.0) periodic_ucs = q, periodic_E50 = value(t, "E50"), periodic_nu = value(t, "nu");
            s3.push_back(c), s1.push_back(c + q);
        }
    p["periodic_ucs"] = periodic_ucs;
    p["periodic_E50"] = periodic_E50;
    p["periodic_nu"] = periodic_nu;
    // the envelopes over sigma_3 / UCS in [0, 0.5]
    const double reference = std::isfinite(p["ucs"]) ? p["ucs"] : periodic_ucs;
    std::vector<double> fit3, fit1;
    for (std::size_t k = 0; k < s3.size(); ++k)
        if (!std::isfinite(reference) || s3[k] <= 0.5 * reference * (1.0 + 1e-9)) fit3.push_back(s3[k]), fit1.push_back(s1[k]);
    p["cohesion"] = p["friction_angle_deg"] = p["envelope_ucs"] = p["hoek_brown_mi"] = p["hoek_brown_ucs"] = NAN;
    try {
        const MohrCoulomb mc = fit_mohr_coulomb(fit3, fit1);
        p["cohesion"] = mc.cohesion;
        p["friction_angle_deg"] = mc.friction_angle_deg;
        p["envelope_ucs"] = envelope_ucs(mc);
    } catch (const std::invalid_argument&) {  // fewer than two confinements in range: no envelope
    }
    try {
        const HoekBrown hb = fit_hoek_brown(fit3, fit1);
        p["hoek_brown_mi"] = hb.mi;
        p["hoek_brown_ucs"] = hb.ucs;
    } catch (const std::invalid_argument&) {
    }
    // the elastic constants of the cut specimen (the periodic cell's when no ucs test ran)
    const double E = std::isfinite(p["E50"]) ? p["E50"] : periodic_E50;
    const double nu = std::isfinite(p["E50"]) ? p["nu"] : periodic_nu;
    const PlaneStrain ps = plane_strain_constants(E, nu);
    p["E_plane_strain"] = ps.E;
    p["nu_plane_strain"] = ps.nu;
    // direct tension if it ran, else the Brazilian
    const double tensile = std::isfinite(p["tensile_strength"]) ? p["tensile_strength"] : p["brazilian_tensile_strength"];
    p["ucs_over_tensile"] = p["ucs"] / tensile;
    return p;
}

}  // namespace

nlohmann::json material_card(const std::vector<SuiteSeed>& seeds) {
    static const char* keys[] = {"ucs", "tensile_strength", "brazilian_tensile_strength", "E50", "nu", "E_plane_strain",
                                 "nu_plane_strain", "cohesion", "friction_angle_deg", "envelope_ucs", "hoek_brown_mi",
                                 "hoek_brown_ucs", "ucs_over_tensile", "crack_initiation_stress", "crack_damage_stress",
                                 "periodic_ucs", "periodic_E50", "periodic_nu"};
    std::vector<std::map<std::string, double>> per_seed;
    nlohmann::json card, ci = nlohmann::json::object(), rows = nlohmann::json::array(), list = nlohmann::json::array();
    for (const SuiteSeed& s : seeds) {
        per_seed.push_back(seed_properties(s));
        nlohmann::json row = {{"seed", s.seed}};
        for (const char* key : keys) row[key] = number(per_seed.back()[key]);
        rows.push_back(row);
        list.push_back(s.seed);
    }
    std::map<std::string, double> mean;
    for (const char* key : keys) {
        // the mean and its 95 % interval over the seeds that measured it
        std::vector<double> v;
        for (const auto& p : per_seed)
            if (std::isfinite(p.at(key))) v.push_back(p.at(key));
        double m = NAN, half = NAN;
        if (!v.empty()) {
            m = 0.0;
            for (double x : v) m += x;
            m /= static_cast<double>(v.size());
        }
        if (v.size() >= 2) {
            double ss = 0.0;
            for (double x : v) ss += (x - m) * (x - m);
            const double sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
            half = student_t975(static_cast<int>(v.size()) - 1) * sd / std::sqrt(static_cast<double>(v.size()));
        }
        mean[key] = m;
        card[key] = number(m);
        ci[key] = std::isfinite(half) ? nlohmann::json::array({m - half, m + half}) : nlohmann::json(nullptr);
    }
    card["ci95"] = ci;
    card["seeds"] = list;
    card["per_seed"] = rows;
    card["ucs_over_tensile_from"] = std::isfinite(mean["tensile_strength"]) ? "direct_tension" : "brazilian";
    card["consistency"] = {{"ucs_cut_over_periodic", number(mean["ucs"] / mean["periodic_ucs"])},
                           {"E50_cut_over_periodic", number(mean["E50"] / mean["periodic_E50"])},
                           {"nu_cut_minus_periodic", number(mean["nu"] - mean["periodic_nu"])},
                           {"envelope_ucs_over_ucs", number(mean["envelope_ucs"] / mean["ucs"])}};
    return card;
}

}  // namespace dembond::lab
