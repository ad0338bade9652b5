/// @file explorer_server.h
/// @brief The explorer's HTTP API and page (cpp-httplib), over one ExplorerSession.
///
/// Routes (every body JSON; `set` is an object of dotted config keys):
/// - `GET /` the page (embedded in the binary);
/// - `GET /api/info` measures, modes, base values;
/// - `POST /api/render {set, preview, format}` → the tone-mapped frame as raw RGB8 (or
///   RGBA8 with alpha 255 at `format: "rgba"`, the page's), rows top first, its size and
///   stats in X-Ibatm-* headers; `preview` (2-16) divides width and height and doubles
///   the step (1: the frame as configured). With
///   `recomposite: true` an ibatm frame may come from the runs of the last one recorded
///   (ExplorerSession::render; within 1e-6 of `ibatm render`'s): X-Ibatm-Recomposited
///   then names the recorded measures, whose weights (and the tone map) the next such
///   frame may change at the cost of a composite. 204 (no content, X-Ibatm-Superseded)
///   when a newer request superseded it;
/// - `POST /api/record {set}` → `{"recorded": [measure names]}`: records the frame so
///   that a later `recomposite` frame moving those weights is composited (none: not
///   ibatm, or its runs do not fit); superseded (204) by any newer frame, as a render;
/// - `POST /api/neighbourhood {set, step}` → each available measure's weight −/+ a step as
///   thumbnails, one RGB8 block after the other; their labels in X-Ibatm-Thumbs;
/// - `POST /api/save {name, set}`, `POST /api/experiment {experiment, variant, set}`,
///   `POST /api/export {name, set}` → files in the save folder.
/// A bad parameter is 400 with `{"error": message}`, the message `ibatm render` prints.
/// With a token every request needs it (`?token=` or the X-Ibatm-Token header), else 403.
/// A render stops between tiles when a newer request supersedes it or its client hangs
/// up (hangup_watch.h); bodies, image sizes and sample counts are limited.
#pragma once

#include "experiments/explorer/explorer_session.h"
#include "experiments/explorer/render_gate.h"
#include "experiments/explorer/save_folder.h"

#include <memory>
#include <mutex>
#include <string>

namespace httplib {
class Server;
}

namespace ibatm {

struct ServerOptions {
    std::string host = "127.0.0.1";
    int port = 8765;                 ///< 0 = any free port
    std::string saveDir = "explorer";
    std::string token;               ///< "" = none needed
    size_t maxBody = 64 * 1024;      ///< bytes of a request body
};

class ExplorerServer {
public:
    ExplorerServer(ExplorerSession& session, ServerOptions options);
    ~ExplorerServer();
    ExplorerServer(const ExplorerServer&) = delete;
    ExplorerServer& operator=(const ExplorerServer&) = delete;

    /// Binds the port. @return the port bound. @throw IoError when it cannot.
    int bind();
    /// Serves until stop(). @throw IoError when listening fails.
    void serve();
    void stop();

private:
    void routes();

    ExplorerSession& mSession;
    ServerOptions mOptions;
    SaveFolder mFolder;
    nlohmann::json mInfo;   ///< info() of the loaded volume and registry, made once
    RenderGate mGate;
    RenderGate mThumbGate;  ///< thumbnails: superseded by any frame or newer thumbnails
    std::mutex mRenderLock; ///< one render at a time: the loaded volume is shared
    std::mutex mWriteLock;  ///< one write into the save folder at a time
    std::unique_ptr<httplib::Server> mHttp;
};

}  // namespace ibatm
