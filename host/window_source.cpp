// The window source (see window_source.h).
#include "host/window_source.h"

#include <SDL2/SDL.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "compositor/frame_convert.h"
#include "host/batch_source.h"
#include "host/control_protocol.h"
#include "host/control_source.h"
#include "host/image_writer.h"
#include "host/level_of_detail.h"
#include "host/stop_signals.h"
#include "src/log.h"

namespace kdswap::host {

using Json = nlohmann::json;

struct WindowSource::Impl {
    SDL_Window* window = nullptr;
    SDL_Renderer* renderer = nullptr;
    SDL_Texture* texture = nullptr;
    int textureWidth = 0, textureHeight = 0;
    LevelOfDetail lod;
    bool dirty = true;  // the parameters changed since the last frame
    bool quit = false;
    // The moves since the last frame, applied as one camera command.
    double azimuth = 0.0, elevation = 0.0, zoom = 1.0, panX = 0.0, panY = 0.0;
    bool dragging = false, panning = false;
    int x = 0, y = 0;
    bool saveAsked = false;
    struct InFlight {
        bool preview = false, save = false;
    } inFlight;
    int frames = 0, saves = 0;
    ImageWriter writer;

    ~Impl() {
        if (texture) SDL_DestroyTexture(texture);
        if (renderer) SDL_DestroyRenderer(renderer);
        if (window) SDL_DestroyWindow(window);
        SDL_Quit();
    }

    // Applies one control message to the session, checked as a script's would be (an invalid
    // one is logged and changes nothing).
    void apply(Session& session, const Json& message) {
        try {
            Json id;
            applyControl(session, parseControlCommand(message.dump(), &id));
            dirty = true;
        } catch (const Error& e) {
            logWarning(e.what());
        }
    }

    void flushMoves(Session& session) {
        if (!azimuth && !elevation && zoom == 1.0 && !panX && !panY) return;
        Json c = {{"cmd", "camera"}};
        if (azimuth) c["azimuth"] = std::clamp(azimuth, -360.0, 360.0);
        if (elevation) c["elevation"] = std::clamp(elevation, -360.0, 360.0);
        if (zoom != 1.0) c["zoom"] = std::clamp(zoom, 1e-3, 1e3);
        if (panX || panY)
            c["pan"] = {std::clamp(panX, -100.0, 100.0), std::clamp(panY, -100.0, 100.0)};
        azimuth = elevation = panX = panY = 0.0;
        zoom = 1.0;
        apply(session, c);
        lod.input();
    }

    void handle(Session& session, const SDL_Event& e) {
        int height = 1;
        SDL_GetWindowSize(window, nullptr, &height);
        const double half = std::max(1, height) / 2.0;
        switch (e.type) {
            case SDL_QUIT:
                quit = true;
                break;
            case SDL_MOUSEBUTTONDOWN:
                dragging = true;
                panning = e.button.button == SDL_BUTTON_RIGHT || (SDL_GetModState() & KMOD_SHIFT);
                x = e.button.x, y = e.button.y;
                break;
            case SDL_MOUSEBUTTONUP:
                if (dragging) {
                    lod.rest();  // let go: the full frame at once
                    dirty = true;
                }
                dragging = false;
                break;
            case SDL_MOUSEMOTION: {
                if (!dragging) break;
                const int dx = e.motion.x - x, dy = e.motion.y - y;
                x = e.motion.x, y = e.motion.y;
                // As the page: 0.4° a pixel; a pan of one half-height moves the view by it.
                if (panning) {
                    panX -= dx / half;
                    panY += dy / half;
                } else {
                    azimuth -= dx * 0.4;
                    elevation += dy * 0.4;
                }
                break;
            }
            case SDL_MOUSEWHEEL:
                zoom *= e.wheel.y > 0 ? 1.1 : 1 / 1.1;
                break;
            case SDL_KEYDOWN:
                key(session, e.key.keysym.sym);
                break;
            case SDL_WINDOWEVENT:
                if (e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED) {
                    // The image follows the window.
                    apply(session,
                          {{"cmd", "set"},
                           {"scene", {{"image", {{"size", {e.window.data1, e.window.data2}}}}}}});
                } else if (e.window.event == SDL_WINDOWEVENT_EXPOSED) {
                    present();
                }
                break;
            default:
                break;
        }
    }

    void key(Session& session, SDL_Keycode k) {
        Json c = {{"cmd", "camera"}};
        switch (k) {
            case SDLK_q:
            case SDLK_ESCAPE:
                quit = true;
                return;
            case SDLK_s:
                saveAsked = true;
                return;
            case SDLK_r:
                c["reset"] = true;
                break;
            case SDLK_o:
                c["parallel_projection"] = !session.scene.baseCamera.parallelProjection;
                break;
            case SDLK_LEFT:
            case SDLK_RIGHT:
                c["azimuth"] = k == SDLK_LEFT ? 5.0 : -5.0;
                break;
            case SDLK_UP:
            case SDLK_DOWN:
                c["elevation"] = k == SDLK_UP ? -5.0 : 5.0;
                break;
            case SDLK_PLUS:
            case SDLK_EQUALS:
            case SDLK_MINUS:
                c["zoom"] = k == SDLK_MINUS ? 1 / 1.1 : 1.1;
                break;
            default:
                return;
        }
        apply(session, c);
        lod.rest();  // a key is a step, not a drag: full quality at once
    }

    // Draws the last frame's texture over the whole window.
    void present() {
        SDL_RenderClear(renderer);
        if (texture) SDL_RenderCopy(renderer, texture, nullptr, nullptr);
        SDL_RenderPresent(renderer);
    }
};

WindowSource::WindowSource(const RenderOptions& o) : impl_(std::make_unique<Impl>()) {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display)
        throw Error(
            "--window: DISPLAY is not set (no display to open a window on; on a remote "
            "host use kdswap serve and a browser: docs/viewer.md)");
    // The software renderer: no GL context on the host (GL lives in node/ only), and linear
    // scaling of previews to the window.
    SDL_SetHint(SDL_HINT_RENDER_DRIVER, "software");
    SDL_SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "linear");
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");  // SIGINT/SIGTERM stay host/stop_signals.h's
    if (SDL_Init(SDL_INIT_VIDEO) != 0)
        throw Error(fmt("--window: cannot open the display ", display, ": ", SDL_GetError()));
    Impl& w = *impl_;
    w.window = SDL_CreateWindow("kdswap", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED, o.width,
                                o.height, SDL_WINDOW_RESIZABLE);
    if (w.window) w.renderer = SDL_CreateRenderer(w.window, -1, SDL_RENDERER_SOFTWARE);
    if (!w.renderer)
        throw Error(
            fmt("--window: cannot make a ", o.width, "x", o.height, " window: ", SDL_GetError()));
    SDL_SetRenderDrawColor(w.renderer, 0, 0, 0, 255);
    w.present();
}

WindowSource::~WindowSource() = default;

std::optional<FrameMessage> WindowSource::next(Session& session) {
    Impl& w = *impl_;
    for (;;) {
        if (stopRequested() || w.quit) return std::nullopt;
        // Wait for input, or until the picture at rest is due; then every waiting event.
        const std::chrono::milliseconds wait =
            w.dirty || w.saveAsked ? std::chrono::milliseconds(0)
                                   : w.lod.untilRefine().value_or(std::chrono::milliseconds(200));
        SDL_Event e;
        if (SDL_WaitEventTimeout(&e, static_cast<int>(std::max<long long>(1, wait.count())))) {
            w.handle(session, e);
            while (SDL_PollEvent(&e)) w.handle(session, e);
        }
        if (w.quit) return std::nullopt;
        w.flushMoves(session);
        if (w.lod.refineDue()) w.dirty = true;  // refine what was shown
        if (!w.dirty && !w.saveAsked) continue;
        FrameMessage m = frameMessage(session.host, session.scene, 0);
        m.params.frame = w.frames++;
        w.inFlight = Impl::InFlight{};
        if (w.saveAsked) {
            w.inFlight.save = true;
            w.saveAsked = false;
        } else if (!w.lod.resting()) {
            w.lod.toPreview(m);
            w.inFlight.preview = true;
        }
        w.dirty = false;
        return m;
    }
}

std::string WindowSource::deliver(const Session& session, const FrameMessage& message,
                                  const comp::Frame& frame, const FrameStats& stats) {
    Impl& w = *impl_;
    const RenderOptions& o = session.host.options;
    if (w.inFlight.save) {
        // s: the full frame into --out's name with the save's number (out_0000.png, …).
        const std::string path = framePath(o.out, w.saves++, 2);
        std::string error = w.writer.submit(path, frame, writeOptions(o));
        if (error.empty()) error = w.writer.finish();
        if (error.empty())
            logInfo(fmt("saved ", path));
        else
            logWarning(error);
    }
    w.lod.shown(w.inFlight.preview, stats.totalSeconds);
    const Image image = comp::toImage(frame);
    const std::vector<unsigned char> rgb = encodeRgb8(image, o.background);
    if (!w.texture || w.textureWidth != frame.width || w.textureHeight != frame.height) {
        if (w.texture) SDL_DestroyTexture(w.texture);
        w.texture = SDL_CreateTexture(w.renderer, SDL_PIXELFORMAT_RGB24,
                                      SDL_TEXTUREACCESS_STREAMING, frame.width, frame.height);
        if (!w.texture)
            return fmt("--window: cannot make a ", frame.width, "x", frame.height,
                       " texture: ", SDL_GetError());
        w.textureWidth = frame.width, w.textureHeight = frame.height;
    }
    SDL_UpdateTexture(w.texture, nullptr, rgb.data(), frame.width * 3);
    w.present();
    char title[160];
    std::snprintf(title, sizeof title, "kdswap: frame %d, %.0f ms%s", message.params.frame,
                  1000.0 * stats.totalSeconds, w.inFlight.preview ? " (preview)" : "");
    SDL_SetWindowTitle(w.window, title);
    return {};
}

std::string WindowSource::finish() { return impl_->writer.finish(); }

}  // namespace kdswap::host
