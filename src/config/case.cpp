#include "bridgelb/config/case.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "bridgelb/core/error.hpp"

namespace bridgelb::config {
namespace {

std::string loc(const toml::node& n, const std::string& file) {
    auto& s = n.source();
    if (s.begin.line == 0) return file + " (--set)";
    return fmt::format("{}:{}", file, s.begin.line);
}

std::string describe(const toml::node& n) {
    std::ostringstream os;
    n.visit([&](auto&& v) {
        if constexpr (toml::is_string<decltype(v)>) os << '"' << v.get() << '"';
        else os << v;
    });
    return os.str();
}

// Splits "a.b[2].c" into ["a", "b", "[2]", "c"].
std::vector<std::string> split_path(const std::string& path) {
    std::vector<std::string> parts;
    std::string cur;
    for (std::size_t i = 0; i < path.size(); ++i) {
        char c = path[i];
        if (c == '.') {
            if (!cur.empty()) parts.push_back(cur), cur.clear();
        } else if (c == '[') {
            if (!cur.empty()) parts.push_back(cur), cur.clear();
            auto j = path.find(']', i);
            parts.push_back(path.substr(i, j - i + 1));
            i = j;
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) parts.push_back(cur);
    return parts;
}

bool numeric(const toml::node& n) { return n.is_integer() || n.is_floating_point(); }

void check_value(const Key& k, const toml::node& n, const std::string& path, const std::string& where) {
    auto bad_type = [&](const std::string& expected) {
        throw InputError(fmt::format("{}: key '{}' = {} has the wrong type: expected {} ({})", where,
                                     path, describe(n), expected, k.help));
    };
    auto check_range = [&](double v) {
        bool lo_bad = k.min_exclusive ? !(v > k.min) : !(v >= k.min);
        bool hi_bad = k.max_exclusive ? !(v < k.max) : !(v <= k.max);
        if (std::isnan(v) || lo_bad || hi_bad)
            throw InputError(fmt::format(
                "{}: key '{}' = {:g}{} is out of range: allowed {}{:g}, {:g}{} — {}", where, path, v,
                k.unit.empty() || k.unit == "1" ? "" : " " + k.unit, k.min_exclusive ? "(" : "[",
                k.min, k.max, k.max_exclusive ? ")" : "]", k.help));
    };
    switch (k.type) {
        case Type::Bool:
            if (!n.is_boolean()) bad_type("true or false");
            break;
        case Type::Int:
            if (!n.is_integer()) bad_type("an integer");
            check_range(double(*n.value<long long>()));
            break;
        case Type::Real:
            if (!numeric(n)) bad_type(fmt::format("a number in {}", k.unit));
            check_range(*n.value<double>());
            break;
        case Type::String: {
            if (!n.is_string()) bad_type("a string");
            if (!k.choices.empty()) {
                auto s = *n.value<std::string>();
                if (std::find(k.choices.begin(), k.choices.end(), s) == k.choices.end())
                    throw InputError(fmt::format("{}: key '{}' = \"{}\" is not one of: {}", where, path,
                                                 s, fmt::join(k.choices, ", ")));
            }
            break;
        }
        case Type::RealArray: {
            auto* a = n.as_array();
            if (!a) bad_type(k.array_size > 0 ? fmt::format("an array of {} numbers", k.array_size)
                                              : "an array of numbers");
            if (k.array_size > 0 && int(a->size()) != k.array_size)
                throw InputError(fmt::format("{}: key '{}' has {} elements, expected {}", where, path,
                                             a->size(), k.array_size));
            for (auto& e : *a) {
                if (!numeric(e)) bad_type("an array of numbers");
                check_range(*e.value<double>());
            }
            break;
        }
        case Type::StringArray: {
            auto* a = n.as_array();
            if (!a) bad_type("an array of strings");
            for (auto& e : *a)
                if (!e.is_string()) bad_type("an array of strings");
            break;
        }
    }
}

void validate_table(const Schema& s, const toml::table& t, const std::string& prefix,
                    const std::string& file) {
    for (auto&& [key, node] : t) {
        const std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
        const Key* k = s.find(path);
        if (k) {
            check_value(*k, node, path, loc(node, file));
            continue;
        }
        if (node.is_table() && s.is_table(path)) {
            validate_table(s, *node.as_table(), path, file);
            continue;
        }
        if (auto* arr = node.as_array(); arr && arr->is_array_of_tables() && s.is_table(path + "[]")) {
            for (std::size_t i = 0; i < arr->size(); ++i)
                validate_table(s, *arr->get(i)->as_table(), fmt::format("{}[{}]", path, i), file);
            continue;
        }
        const std::string near = s.nearest(path);
        throw InputError(fmt::format("{}: unknown key '{}'{} (see docs/user-guide.md for every key)",
                                     loc(node, file), path,
                                     near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
    }
    // Required keys of this table.
    const std::string g = generic_path(prefix);
    for (auto& k : s.keys()) {
        if (!k.required) continue;
        auto dot = k.path.rfind('.');
        std::string parent = dot == std::string::npos ? "" : k.path.substr(0, dot);
        if (parent != g) continue;
        std::string leaf = k.path.substr(dot == std::string::npos ? 0 : dot + 1);
        if (!t.contains(leaf))
            throw InputError(fmt::format("{}: missing required key '{}{}' — {}{}", file,
                                         prefix.empty() ? "" : prefix + ".", leaf, k.help,
                                         k.unit.empty() || k.unit == "1" ? "" : " [" + k.unit + "]"));
    }
}

void apply_override(toml::table& root, const std::string& kv) {
    auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError(fmt::format("--set '{}': expected section.key=value", kv));
    const std::string path = kv.substr(0, eq), text = kv.substr(eq + 1);
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
        parsed = toml::table{{"v", text}};  // a bare word is a string
    }
    auto parts = split_path(path);
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
        const std::string& p = parts[i];
        if (i + 1 < parts.size() && parts[i + 1][0] == '[') {
            std::size_t idx = std::stoul(parts[i + 1].substr(1));
            auto* arr = (*t)[p].as_array();
            if (!arr || idx >= arr->size() || !arr->get(idx)->is_table())
                throw InputError(fmt::format("--set '{}': there is no table {}[{}] in the case", kv, p, idx));
            t = arr->get(idx)->as_table();
            ++i;
            continue;
        }
        if (!t->contains(p)) t->insert(p, toml::table{});
        t = (*t)[p].as_table();
        if (!t) throw InputError(fmt::format("--set '{}': '{}' is not a table", kv, p));
    }
    t->insert_or_assign(parts.back(), *parsed["v"].node());
}

}  // namespace

Case Case::load(const std::string& file, const std::vector<std::string>& overrides) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(fmt::format("cannot open case file '{}': check the path", file));
    std::stringstream ss;
    ss << in.rdbuf();
    return parse(ss.str(), file, overrides);
}

Case Case::parse(const std::string& text, const std::string& file_name,
                 const std::vector<std::string>& overrides) {
    Case c;
    c.text_ = text, c.file_ = file_name, c.overrides_ = overrides;
    try {
        c.root_ = toml::parse(text, file_name);
    } catch (const toml::parse_error& e) {
        throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", file_name,
                                     e.source().begin.line, e.source().begin.column, e.description()));
    }
    for (auto& kv : overrides) apply_override(c.root_, kv);
    validate_table(schema(), c.root_, "", file_name);
    return c;
}

const toml::node* Case::node(const std::string& path) const {
    auto parts = split_path(path);
    const toml::node* n = &root_;
    for (auto& p : parts) {
        if (p[0] == '[') {
            auto* a = n->as_array();
            std::size_t idx = std::stoul(p.substr(1));
            if (!a || idx >= a->size()) return nullptr;
            n = a->get(idx);
        } else {
            auto* t = n->as_table();
            if (!t) return nullptr;
            n = t->get(p);
            if (!n) return nullptr;
        }
    }
    return n;
}

const Key& Case::key(const std::string& path) const {
    const Key* k = schema().find(path);
    if (!k) throw std::logic_error("bridgelb: code asked for key '" + path + "' that is not in the schema");
    return *k;
}

bool Case::has(const std::string& path) const { return node(path) != nullptr; }

std::string Case::where(const std::string& path) const {
    const toml::node* n = node(path);
    if (!n) return file_ + " (default of '" + path + "')";
    return loc(*n, file_);
}

void Case::fail(const std::string& path, const std::string& what) const {
    throw InputError(fmt::format("{}: key '{}': {}", where(path), path, what));
}

namespace {
template <class T>
const T* default_as(const Key& k) { return std::get_if<T>(&k.default_value); }
}  // namespace

double Case::real(const std::string& path) const {
    const Key& k = key(path);
    if (auto* n = node(path)) return *n->value<double>();
    if (auto* d = default_as<double>(k)) return *d;
    if (auto* i = default_as<long long>(k)) return double(*i);
    fail(path, "missing required key — " + k.help + (k.unit.empty() ? "" : " [" + k.unit + "]"));
}

long long Case::integer(const std::string& path) const {
    const Key& k = key(path);
    if (auto* n = node(path)) return *n->value<long long>();
    if (auto* d = default_as<long long>(k)) return *d;
    fail(path, "missing required key — " + k.help);
}

bool Case::flag(const std::string& path) const {
    const Key& k = key(path);
    if (auto* n = node(path)) return *n->value<bool>();
    if (auto* d = default_as<bool>(k)) return *d;
    fail(path, "missing required key — " + k.help);
}

std::string Case::str(const std::string& path) const {
    const Key& k = key(path);
    if (auto* n = node(path)) return *n->value<std::string>();
    if (auto* d = default_as<std::string>(k)) return *d;
    fail(path, "missing required key — " + k.help);
}

std::vector<double> Case::reals(const std::string& path) const {
    const Key& k = key(path);
    if (auto* n = node(path)) {
        std::vector<double> v;
        for (auto& e : *n->as_array()) v.push_back(*e.value<double>());
        return v;
    }
    if (auto* d = default_as<std::vector<double>>(k)) return *d;
    fail(path, "missing required key — " + k.help + (k.unit.empty() ? "" : " [" + k.unit + "]"));
}

std::vector<std::string> Case::strings(const std::string& path) const {
    const Key& k = key(path);
    if (auto* n = node(path)) {
        std::vector<std::string> v;
        for (auto& e : *n->as_array()) v.push_back(*e.value<std::string>());
        return v;
    }
    if (auto* d = default_as<std::vector<std::string>>(k)) return *d;
    fail(path, "missing required key — " + k.help);
}

Vec3 Case::vec3(const std::string& path) const {
    auto v = reals(path);
    if (v.size() != 3) fail(path, fmt::format("expected 3 numbers, got {}", v.size()));
    return Vec3(v[0], v[1], v[2]);
}

std::size_t Case::count(const std::string& array_path) const {
    auto* n = node(array_path);
    if (!n) return 0;
    auto* a = n->as_array();
    return a ? a->size() : 0;
}

}  // namespace bridgelb::config
