#include "bridgelb/config/schema.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <regex>

namespace bridgelb::config {

std::string generic_path(const std::string& path) {
    static const std::regex index(R"(\[[0-9]+\])");
    return std::regex_replace(path, index, "[]");
}

void Schema::add(Key k) {
    auto it = std::find_if(keys_.begin(), keys_.end(), [&](const Key& x) { return x.path == k.path; });
    if (it != keys_.end()) {
        *it = std::move(k);  // a later registration refines an earlier one
        return;
    }
    keys_.push_back(std::move(k));
    std::sort(keys_.begin(), keys_.end(), [](const Key& a, const Key& b) { return a.path < b.path; });
}

const Key* Schema::find(const std::string& path) const {
    const std::string g = generic_path(path);
    auto it = std::lower_bound(keys_.begin(), keys_.end(), g,
                               [](const Key& k, const std::string& p) { return k.path < p; });
    return it != keys_.end() && it->path == g ? &*it : nullptr;
}

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}
}  // namespace

std::string Schema::nearest(const std::string& path) const {
    const std::string g = generic_path(path);
    // Prefer keys of the same section: weight the distance of the last component.
    std::string best;
    std::size_t best_d = std::size_t(-1);
    for (auto& k : keys_) {
        std::size_t d = edit_distance(g, k.path);
        if (d < best_d) best_d = d, best = k.path;
    }
    return best;
}

bool Schema::is_table(const std::string& path) const {
    const std::string g = generic_path(path) + ".";
    return std::any_of(keys_.begin(), keys_.end(),
                       [&](const Key& k) { return k.path.compare(0, g.size(), g) == 0; });
}

Schema& schema() {
    static Schema s;
    return s;
}

bool add_schema_section(void (*fn)(Schema&)) {
    fn(schema());
    return true;
}

Key real_key(std::string path, std::string unit, std::string help, std::optional<double> def,
             double min, double max) {
    Key k;
    k.path = std::move(path), k.type = Type::Real, k.unit = std::move(unit), k.help = std::move(help);
    if (def) k.default_value = *def;
    k.min = min, k.max = max;
    return k;
}

Key positive_key(std::string path, std::string unit, std::string help, std::optional<double> def) {
    Key k = real_key(std::move(path), std::move(unit), std::move(help), def, 0.0);
    k.min_exclusive = true;
    return k;
}

Key int_key(std::string path, std::string help, std::optional<long long> def, double min, double max) {
    Key k;
    k.path = std::move(path), k.type = Type::Int, k.unit = "1", k.help = std::move(help);
    if (def) k.default_value = *def;
    k.min = min, k.max = max;
    return k;
}

Key bool_key(std::string path, std::string help, bool def) {
    Key k;
    k.path = std::move(path), k.type = Type::Bool, k.help = std::move(help), k.default_value = def;
    return k;
}

Key string_key(std::string path, std::string help, std::optional<std::string> def,
               std::vector<std::string> choices) {
    Key k;
    k.path = std::move(path), k.type = Type::String, k.help = std::move(help);
    if (def) k.default_value = *def;
    k.choices = std::move(choices);
    return k;
}

Key vec3_key(std::string path, std::string unit, std::string help, std::optional<std::vector<double>> def) {
    Key k = real_array_key(std::move(path), std::move(unit), std::move(help), std::move(def));
    k.array_size = 3;
    return k;
}

Key real_array_key(std::string path, std::string unit, std::string help,
                   std::optional<std::vector<double>> def) {
    Key k;
    k.path = std::move(path), k.type = Type::RealArray, k.unit = std::move(unit), k.help = std::move(help);
    if (def) k.default_value = *def;
    return k;
}

namespace {
std::string type_name(const Key& k) {
    switch (k.type) {
        case Type::Bool: return "bool";
        case Type::Int: return "integer";
        case Type::Real: return "real";
        case Type::String: return k.choices.empty() ? "string" : "choice";
        case Type::RealArray: return k.array_size > 0 ? fmt::format("real[{}]", k.array_size) : "real[]";
        case Type::StringArray: return "string[]";
    }
    return "?";
}

std::string num(double v) {
    if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
    return fmt::format("{:g}", v);
}

std::string default_text(const Key& k) {
    struct V {
        std::string operator()(std::monostate) const { return ""; }
        std::string operator()(bool b) const { return b ? "true" : "false"; }
        std::string operator()(long long i) const { return std::to_string(i); }
        std::string operator()(double d) const { return fmt::format("{:g}", d); }
        std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
        std::string operator()(const std::vector<double>& v) const {
            return fmt::format("[{}]", fmt::join(v, ", "));
        }
        std::string operator()(const std::vector<std::string>& v) const {
            return fmt::format("[\"{}\"]", fmt::join(v, "\", \""));
        }
    };
    if (std::holds_alternative<std::monostate>(k.default_value)) return k.required ? "*required*" : "—";
    return "`" + std::visit(V{}, k.default_value) + "`";
}

std::string range_text(const Key& k) {
    if (!k.choices.empty()) return "`" + fmt::format("{}", fmt::join(k.choices, "` \\| `")) + "`";
    if (k.type == Type::Bool || k.type == Type::String || k.type == Type::StringArray) return "";
    if (std::isinf(k.min) && std::isinf(k.max)) return "any";
    return fmt::format("{}{}, {}{}", k.min_exclusive ? "(" : "[", num(k.min), num(k.max),
                       k.max_exclusive ? ")" : "]");
}
}  // namespace

std::string to_markdown(const Schema& s) {
    std::map<std::string, std::vector<const Key*>> sections;
    for (auto& k : s.keys()) sections[k.path.substr(0, k.path.find_first_of(".["))].push_back(&k);
    std::string out;
    for (auto& [name, keys] : sections) {
        out += fmt::format("### `[{}]`\n\n| key | type | unit | allowed | default | meaning |\n|---|---|---|---|---|---|\n", name);
        for (auto* k : keys)
            out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k->path, type_name(*k),
                               k->unit.empty() ? "" : k->unit, range_text(*k), default_text(*k), k->help);
        out += "\n";
    }
    return out;
}

}  // namespace bridgelb::config
