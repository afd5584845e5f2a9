// eigen_adapter: Eigen 3.4's Quaterniond behind quatspec's verify protocol (docs/verify.md).
//
// Reads one JSON request per line from stdin, {"op": ..., "case": ..., "inputs": {...}},
// and answers one line: {"outputs": {...}} or {"not_provided": true}.  Values only (Eigen
// has no Jacobians).  Convention mapping (quatspec -> Eigen):
//   order      quatspec (w, x, y, z) -> Quaterniond(w, x, y, z); Eigen stores x, y, z, w
//   product    both Hamilton, q * p applies p first
//   rotate     q * v (Eigen's _transformVector, which assumes |q| = 1)
//   from_matrix  Quaterniond(Matrix3d), either sign (verify compares it up to q ~ -q)
//   to_axis_angle / from_axis_angle  AngleAxisd
//   slerp_shortest  q0.slerp(t, q1) (Eigen has only the shortest-path form: slerp is not provided)
//   distance_intrinsic  q.angularDistance(p) / 2 (Eigen gives the full rotation angle)
// Build: g++ -std=c++17 -O2 -I/usr/include/eigen3 eigen_adapter.cpp -o eigen_adapter
#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

// The subset of JSON the requests use: objects, arrays, strings, numbers, true/false/null.
struct Json {
    enum Kind { Null, Bool, Number, String, Array, Object } kind = Null;
    double number = 0;
    std::string text;
    std::vector<Json> items;
    std::map<std::string, Json> fields;
};

struct Parser {
    const std::string &s;
    size_t i = 0;
    explicit Parser(const std::string &src) : s(src) {}
    void ws() { while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) i++; }
    [[noreturn]] void fail(const char *what) { throw std::string(what) + " at column " + std::to_string(i + 1); }
    std::string str() {
        if (s[i] != '"') fail("expected a string");
        std::string out;
        for (i++; i < s.size() && s[i] != '"'; i++) {
            if (s[i] == '\\' && i + 1 < s.size()) {
                i++;
                char c = s[i];
                out += c == 'n' ? '\n' : c == 't' ? '\t' : c;  // \uXXXX is not needed by the requests
            } else {
                out += s[i];
            }
        }
        if (i >= s.size()) fail("unterminated string");
        i++;
        return out;
    }
    Json value() {
        ws();
        Json v;
        if (i >= s.size()) fail("unexpected end of line");
        char c = s[i];
        if (c == '{') {
            v.kind = Json::Object;
            i++;
            ws();
            if (s[i] == '}') { i++; return v; }
            for (;;) {
                ws();
                std::string k = str();
                ws();
                if (s[i] != ':') fail("expected ':'");
                i++;
                v.fields[k] = value();
                ws();
                if (s[i] == ',') { i++; continue; }
                if (s[i] == '}') { i++; return v; }
                fail("expected ',' or '}'");
            }
        }
        if (c == '[') {
            v.kind = Json::Array;
            i++;
            ws();
            if (s[i] == ']') { i++; return v; }
            for (;;) {
                v.items.push_back(value());
                ws();
                if (s[i] == ',') { i++; continue; }
                if (s[i] == ']') { i++; return v; }
                fail("expected ',' or ']'");
            }
        }
        if (c == '"') {
            v.kind = Json::String;
            v.text = str();
            return v;
        }
        if (s.compare(i, 4, "true") == 0) { i += 4; v.kind = Json::Bool; v.number = 1; return v; }
        if (s.compare(i, 5, "false") == 0) { i += 5; v.kind = Json::Bool; return v; }
        if (s.compare(i, 4, "null") == 0) { i += 4; return v; }
        char *end = nullptr;
        v.number = std::strtod(s.c_str() + i, &end);
        if (end == s.c_str() + i) fail("expected a value");
        v.kind = Json::Number;
        i = static_cast<size_t>(end - s.c_str());
        return v;
    }
};

double num(const Json &j) {
    if (j.kind == Json::Number) return j.number;
    if (j.kind == Json::String) return std::strtod(j.text.c_str(), nullptr);  // "nan", "inf", "-inf"
    throw std::string("expected a number");
}

std::vector<double> arr(const Json &inputs, const char *name, size_t n) {
    auto it = inputs.fields.find(name);
    if (it == inputs.fields.end() || it->second.items.size() != n) throw std::string("bad input ") + name;
    std::vector<double> out;
    for (const Json &x : it->second.items) out.push_back(num(x));
    return out;
}

double scalar(const Json &inputs, const char *name) {
    auto it = inputs.fields.find(name);
    if (it == inputs.fields.end()) throw std::string("missing input ") + name;
    return num(it->second);
}

Eigen::Quaterniond quat(const Json &inputs, const char *name) {
    std::vector<double> v = arr(inputs, name, 4);
    return Eigen::Quaterniond(v[0], v[1], v[2], v[3]);  // (w, x, y, z)
}

Eigen::Vector3d vec3(const Json &inputs, const char *name) {
    std::vector<double> v = arr(inputs, name, 3);
    return Eigen::Vector3d(v[0], v[1], v[2]);
}

std::string fmt(double x) {
    if (std::isnan(x)) return "\"nan\"";
    if (std::isinf(x)) return x > 0 ? "\"inf\"" : "\"-inf\"";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return buf;
}

std::string list(const std::vector<double> &v) {
    std::string s = "[";
    for (size_t k = 0; k < v.size(); k++) s += (k ? "," : "") + fmt(v[k]);
    return s + "]";
}

std::vector<double> wxyz(const Eigen::Quaterniond &q) { return {q.w(), q.x(), q.y(), q.z()}; }
std::vector<double> xyz(const Eigen::Vector3d &v) { return {v.x(), v.y(), v.z()}; }

std::string out(const std::vector<double> &v) { return "{\"outputs\":{\"out\":" + list(v) + "}}"; }

std::string answer(const std::string &op, const Json &in) {
    using Eigen::Quaterniond;
    if (op == "multiply") return out(wxyz(quat(in, "q") * quat(in, "p")));
    if (op == "conjugate") return out(wxyz(quat(in, "q").conjugate()));
    if (op == "inverse") return out(wxyz(quat(in, "q").inverse()));
    if (op == "norm") return out({quat(in, "q").norm()});
    if (op == "dot") return out({quat(in, "q").dot(quat(in, "p"))});
    if (op == "normalize") return out(wxyz(quat(in, "q").normalized()));
    if (op == "rotate") return out(xyz(quat(in, "q") * vec3(in, "v")));
    if (op == "to_matrix") {
        Eigen::Matrix3d R = quat(in, "q").toRotationMatrix();
        std::vector<double> v;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) v.push_back(R(r, c));  // row-major
        return out(v);
    }
    if (op == "from_matrix") {
        std::vector<double> m = arr(in, "R", 9);
        Eigen::Matrix3d R;
        R << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
        Quaterniond q(R);
        return out(wxyz(q));
    }
    if (op == "from_axis_angle")
        return out(wxyz(Quaterniond(Eigen::AngleAxisd(scalar(in, "angle"), vec3(in, "axis")))));
    if (op == "to_axis_angle") {
        Eigen::AngleAxisd aa(quat(in, "q"));
        return "{\"outputs\":{\"axis\":" + list(xyz(aa.axis())) + ",\"angle\":" + list({aa.angle()}) + "}}";
    }
    if (op == "slerp_shortest")
        return out(wxyz(quat(in, "q0").slerp(scalar(in, "t"), quat(in, "q1"))));
    if (op == "distance_intrinsic") return out({quat(in, "q").angularDistance(quat(in, "p")) / 2});
    return "{\"not_provided\":true}";
}

}  // namespace

int main() {
    std::ios::sync_with_stdio(false);
    std::string line;
    while (std::getline(std::cin, line)) {
        if (line.empty()) continue;
        std::string reply;
        try {
            Parser p(line);
            Json req = p.value();
            auto op = req.fields.find("op");
            auto in = req.fields.find("inputs");
            if (op == req.fields.end() || in == req.fields.end()) throw std::string("request without op or inputs");
            reply = answer(op->second.text, in->second);
        } catch (const std::string &e) {
            reply = "{\"error\":\"" + e + "\"}";
        }
        std::cout << reply << '\n';
    }
    std::cout.flush();
    return 0;
}
