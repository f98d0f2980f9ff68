#include "bridgelb/validation/registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

namespace bridgelb::validation {
namespace {
std::map<std::string, Case>& table() {
    static std::map<std::string, Case> cases;  // function-local: safe from init-order issues
    return cases;
}
}  // namespace

Result compare(std::string name, std::string quantity, double value, double reference,
               double tolerance, std::string source) {
    Result r;
    r.name = std::move(name);
    r.quantity = std::move(quantity);
    r.value = value;
    r.reference = reference;
    r.rel_error = reference != 0 ? std::abs(value - reference) / std::abs(reference)
                                 : std::abs(value - reference);
    r.tolerance = tolerance;
    r.pass = std::isfinite(r.rel_error) && r.rel_error <= tolerance;
    r.source = std::move(source);
    return r;
}

nlohmann::json to_json(const Result& r) {
    nlohmann::json j{{"name", r.name},           {"quantity", r.quantity},
                     {"value", r.value},         {"reference", r.reference},
                     {"rel_error", r.rel_error}, {"tolerance", r.tolerance},
                     {"pass", r.pass},           {"source", r.source}};
    for (auto& [k, v] : r.extra.items()) j[k] = v;
    return j;
}

bool add_case(Case c) {
    auto name = c.name;
    table()[name] = std::move(c);
    return true;
}

std::vector<Case> all_cases() {
    std::vector<Case> out;
    for (auto& [name, c] : table()) out.push_back(c);
    return out;
}

const Case* find_case(const std::string& name) {
    auto it = table().find(name);
    return it == table().end() ? nullptr : &it->second;
}

std::string output_dir() {
    const char* d = std::getenv("BRIDGELB_VALIDATION_OUT");
    return d ? std::string(d) : std::string();
}

}  // namespace bridgelb::validation
