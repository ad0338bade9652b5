#include "experiments/explorer/explorer_server.h"

#include "core/errors.h"
#include "core/image_io.h"
#include "core/tonemap.h"
#include "experiments/explorer/explorer_page.h"
#include "experiments/explorer/frame_bytes.h"
#include "experiments/explorer/hangup_watch.h"

#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace ibatm {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Superseded is a success without content (204), not an error: browsers log every
// 4xx/5xx response of a fetch in the console, and superseding is the normal case.
constexpr int kStatusSuperseded = 204, kStatusBad = 400, kStatusForbidden = 403, kStatusFailed = 500;

/// A status with its message, for the handler wrapper to answer.
struct HttpError {
    int status;
    std::string message;
};

json requestBody(const httplib::Request& req)
{
    json b = json::parse(req.body, nullptr, false);
    if (b.is_discarded() || !b.is_object()) throw UsageError("the request body must be a JSON object");
    return b;
}

const json& setOf(const json& body)
{
    static const json kEmpty = json::object();
    const auto it = body.find("set");
    return it == body.end() ? kEmpty : *it;
}

std::string stringField(const json& body, const char* key)
{
    const auto it = body.find(key);
    if (it == body.end() || !it->is_string()) throw UsageError(std::string("the request needs a string \"") + key + "\"");
    return it->get<std::string>();
}

int intField(const json& body, const char* key, int def, int lo, int hi)
{
    const auto it = body.find(key);
    if (it == body.end()) return def;
    if (!it->is_number_integer() || it->get<long long>() < lo || it->get<long long>() > hi)
        throw UsageError(std::string("\"") + key + "\" must be an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
    return it->get<int>();
}

bool boolField(const json& body, const char* key)
{
    const auto it = body.find(key);
    if (it == body.end()) return false;
    if (!it->is_boolean()) throw UsageError(std::string("\"") + key + "\" must be true or false");
    return it->get<bool>();
}

/// A request's "format": "rgb" (the default) or "rgba" (the page's: ImageData's layout).
int channelsOf(const json& body)
{
    const auto it = body.find("format");
    if (it == body.end()) return 3;
    if (it->is_string() && *it == "rgb") return 3;
    if (it->is_string() && *it == "rgba") return 4;
    throw UsageError("\"format\" must be \"rgb\" or \"rgba\"");
}

Image display(const RenderResult& r, const RenderSettings& s)
{
    return toneMap(r.image, s.tonemap.brightness, s.tonemap.contrast, s.tonemap.gamma);
}

void answer(httplib::Response& res, int status, const json& body)
{
    res.status = status;
    res.set_content(body.dump(), "application/json");
}

/// Runs a handler, turning what it throws into its status: a bad parameter (any
/// ibatm::Error but an I/O failure) is 400 with the message `ibatm render` prints.
template <class Fn>
httplib::Server::Handler guarded(Fn fn)
{
    return [fn](const httplib::Request& req, httplib::Response& res) {
        try {
            fn(req, res);
        } catch (const HttpError& e) {
            if (e.status == kStatusSuperseded) {
                res.status = e.status;
                res.set_header("X-Ibatm-Superseded", "1");
            } else {
                answer(res, e.status, {{"error", e.message}});
            }
        } catch (const IoError& e) {
            answer(res, kStatusFailed, {{"error", e.what()}});
        } catch (const Error& e) {
            answer(res, kStatusBad, {{"error", e.what()}});
        } catch (const std::exception& e) {
            answer(res, kStatusFailed, {{"error", std::string("internal error: ") + e.what()}});
        }
    };
}

bool sameToken(const std::string& a, const std::string& b)
{
    if (a.size() != b.size()) return false;
    unsigned char diff = 0;
    for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

/// Runs `work` under the render lock for the request holding `ticket` of `gate`: not
/// at all when a newer request took the gate meanwhile, stopped between tiles (by
/// `stop`) when one takes it or the client hangs up. @throw HttpError 204 either way.
template <class Work>
auto runGated(std::mutex& renderLock, RenderGate& gate, uint64_t ticket, const httplib::Request& req,
              std::atomic<uint64_t>& stop, Work work)
{
    decltype(work()) out;
    {
        const std::lock_guard lock(renderLock);
        const RenderGate::Active active(gate, stop);
        if (!gate.current(ticket)) throw HttpError{kStatusSuperseded, "superseded by a newer request"};
        const HangupWatch watch(req.remote_addr, req.remote_port, req.local_port, stop);
        out = work();
    }
    if (stop.load() != 0) throw HttpError{kStatusSuperseded, "superseded by a newer request"};
    return out;
}

void scaleDown(CameraSettings& c, int divisor)
{
    c.width = std::max(1, (c.width + divisor - 1) / divisor);
    c.height = std::max(1, (c.height + divisor - 1) / divisor);
}

}  // namespace

ExplorerServer::ExplorerServer(ExplorerSession& session, ServerOptions options)
    : mSession(session), mOptions(std::move(options)), mFolder(mOptions.saveDir),
      mInfo(session.info()), mHttp(std::make_unique<httplib::Server>())
{
    routes();
}

ExplorerServer::~ExplorerServer() = default;

int ExplorerServer::bind()
{
    const int port = mOptions.port == 0 ? mHttp->bind_to_any_port(mOptions.host)
                                        : (mHttp->bind_to_port(mOptions.host, mOptions.port) ? mOptions.port : -1);
    if (port < 0)
        throw IoError(mOptions.host + ":" + std::to_string(mOptions.port), "cannot listen there (in use? try --port)");
    return port;
}

void ExplorerServer::serve()
{
    if (!mHttp->listen_after_bind()) throw IoError(mOptions.host, "the server stopped listening");
}

void ExplorerServer::stop() { mHttp->stop(); }

void ExplorerServer::routes()
{
    httplib::Server& http = *mHttp;
    // SO_REUSEADDR only: cpp-httplib's default also sets SO_REUSEPORT, with which a
    // second explorer binds the same port and the kernel splits requests between them.
    http.set_socket_options([](socket_t sock) {
        const int yes = 1;
        ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    // No Nagle: a frame's last partial segment otherwise waits for the browser's delayed
    // ACK of the one before (~40 ms on loopback; a 64² preview's body came that late).
    http.set_tcp_nodelay(true);
    http.set_payload_max_length(mOptions.maxBody);
    http.set_read_timeout(5, 0);
    http.set_write_timeout(5, 0);
    http.set_keep_alive_timeout(5);
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        if (mOptions.token.empty()) return httplib::Server::HandlerResponse::Unhandled;
        const std::string given = req.has_header("X-Ibatm-Token") ? req.get_header_value("X-Ibatm-Token")
                                                                  : req.get_param_value("token");
        if (sameToken(given, mOptions.token)) return httplib::Server::HandlerResponse::Unhandled;
        answer(res, kStatusForbidden, {{"error", "this explorer needs the token printed when it started"}});
        return httplib::Server::HandlerResponse::Handled;
    });
    http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        answer(res, kStatusFailed, {{"error", "internal error"}});
    });

    http.Get("/", [](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-store");
        res.set_content(kExplorerPage, "text/html; charset=utf-8");
    });
    http.Get("/api/info", guarded([this](const httplib::Request&, httplib::Response& res) {
        answer(res, 200, mInfo);
    }));

    http.Post("/api/render", guarded([this](const httplib::Request& req, httplib::Response& res) {
        const json body = requestBody(req);
        ExploreFrame frame = mSession.parse(setOf(body));
        const int preview = intField(body, "preview", 1, 1, 16);
        const int channels = channelsOf(body);
        const bool recomposite = boolField(body, "recomposite");
        scaleDown(frame.settings.camera, preview);
        // A preview also takes half the samples along each ray (VTK's interactive sample
        // distance): its rays are far apart, so each sample misses the caches, and half
        // the samples is half its time; opacity correction keeps the look (SPEC §3).
        if (preview > 1) frame.settings.sampling.step *= 2;
        std::atomic<uint64_t> stop{0};
        frame.settings.cancel = {&stop, 0};
        const uint64_t ticket = mGate.ticket();
        mThumbGate.ticket();  // a moving view makes the thumbnails of the old one moot
        std::vector<std::string> recorded;
        const RenderResult r = runGated(mRenderLock, mGate, ticket, req, stop,
                                        [&] { return mSession.render(frame, recomposite, &recorded); });
        std::string bytes = frameBytes(r.image, frame.settings.tonemap, channels);
        const auto& s = r.stats;
        res.set_header("X-Ibatm-Width", std::to_string(s.width));
        res.set_header("X-Ibatm-Height", std::to_string(s.height));
        res.set_header("X-Ibatm-Render-Ms", std::to_string(s.renderMs));
        res.set_header("X-Ibatm-Samples", std::to_string(s.samplesEvaluated));
        res.set_header("X-Ibatm-Samples-Nominal", std::to_string(s.samplesNominal));
        if (!recorded.empty()) {
            std::string names;
            for (const auto& n : recorded) names += (names.empty() ? "" : ",") + n;
            res.set_header("X-Ibatm-Recomposited", names);
        }
        res.set_content(std::move(bytes), "application/octet-stream");
    }));

    http.Post("/api/record", guarded([this](const httplib::Request& req, httplib::Response& res) {
        ExploreFrame frame = mSession.parse(setOf(requestBody(req)));
        std::atomic<uint64_t> stop{0};
        frame.settings.cancel = {&stop, 0};
        const uint64_t ticket = mGate.ticket();  // a newer frame supersedes it, as a render
        const std::vector<std::string> recorded =
            runGated(mRenderLock, mGate, ticket, req, stop, [&] { return mSession.record(frame); });
        answer(res, 200, {{"recorded", recorded}});
    }));

    http.Post("/api/neighbourhood", guarded([this](const httplib::Request& req, httplib::Response& res) {
        const json body = requestBody(req);
        const json& set = setOf(body);
        const ExploreFrame centre = mSession.parse(set);
        const int side = intField(body, "size", 96, 16, 256);
        json labels = json::array();
        std::vector<ExploreFrame> frames;
        if (centre.settings.compositing.mode == Mode::Ibatm) {
            const YAML::Node weights = YAML::Clone(centre.resolved["compositing"]["weights"]);
            for (const auto& m : mInfo["measures"]) {
                if (!m["available"].get<bool>()) continue;
                const std::string name = m["name"];
                const double w = weights[name] ? weights[name].as<double>() : 0.0;
                const bool log = m["scale"] == "log";
                for (const int sign : {-1, +1}) {
                    double v = log ? (sign > 0 ? std::max(w * 2, m["min"].get<double>()) : w / 2)
                                   : std::max(0.0, w + sign * 0.25);
                    if (log && sign < 0 && v < m["min"].get<double>()) v = 0;
                    json s = set;
                    s["compositing.weights." + name] = v;
                    frames.push_back(mSession.parse(s));
                    auto& cam = frames.back().settings.camera;
                    scaleDown(cam, std::max(1, (std::max(cam.width, cam.height) + side - 1) / side));
                    labels.push_back({{"measure", name}, {"sign", sign}, {"weight", v},
                                      {"width", cam.width}, {"height", cam.height}});
                }
            }
        }
        std::atomic<uint64_t> stop{0};
        for (auto& f : frames) f.settings.cancel = {&stop, 0};
        const uint64_t ticket = mThumbGate.ticket();
        const std::vector<RenderResult> results =
            runGated(mRenderLock, mThumbGate, ticket, req, stop, [&] { return mSession.renderMany(frames); });
        std::string bytes;
        for (size_t i = 0; i < results.size(); ++i) bytes += frameBytes(results[i].image, frames[i].settings.tonemap, 3);
        res.set_header("X-Ibatm-Thumbs", labels.dump());
        res.set_content(std::move(bytes), "application/octet-stream");
    }));

    http.Post("/api/save", guarded([this](const httplib::Request& req, httplib::Response& res) {
        const json body = requestBody(req);
        const std::string name = stringField(body, "name");
        const std::string yaml = mSession.configYaml(mSession.parse(setOf(body)));
        const std::lock_guard lock(mWriteLock);
        answer(res, 200, {{"file", mFolder.saveConfig(name, yaml)}});
    }));

    http.Post("/api/experiment", guarded([this](const httplib::Request& req, httplib::Response& res) {
        const json body = requestBody(req);
        const std::string experiment = stringField(body, "experiment");
        const std::string variant = stringField(body, "variant");
        const json& set = setOf(body);
        mSession.parse(set);  // only valid variants go in
        YAML::Emitter e;
        e << YAML::Flow << ExplorerSession::setYaml(set);
        const std::string base = mSession.configYaml(mSession.parse(json::object()));
        const std::lock_guard lock(mWriteLock);
        answer(res, 200, {{"file", mFolder.addVariant(experiment, variant, base, e.c_str())}});
    }));

    http.Post("/api/export", guarded([this](const httplib::Request& req, httplib::Response& res) {
        const json body = requestBody(req);
        const std::string name = stringField(body, "name");
        ExploreFrame frame = mSession.parse(setOf(body));
        std::atomic<uint64_t> stop{0};  // raised only when the client hangs up: no files then
        frame.settings.cancel = {&stop, 0};
        RenderResult r;
        {
            const std::lock_guard lock(mRenderLock);
            const HangupWatch watch(req.remote_addr, req.remote_port, req.local_port, stop);
            r = mSession.render(frame);
        }
        if (stop.load() != 0) throw HttpError{kStatusSuperseded, "the client hung up"};
        const std::string exr = mFolder.path(name, ".exr"), png = mFolder.path(name, ".png");
        const std::lock_guard lock(mWriteLock);
        OutputBatch batch;
        batch.addImage(r.image, exr);
        batch.addImage(display(r, frame.settings), png);
        batch.commit();
        answer(res, 200, {{"exr", fs::path(exr).filename().string()}, {"png", fs::path(png).filename().string()}});
    }));
}

}  // namespace ibatm
