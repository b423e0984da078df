openapi: 3.1.0
info:
  title: Glint
  version: 0.1.0
  summary: Spectral BRDFs of varnished, brushed metals.
  description: |
    Glint computes the bidirectional reflectance distribution function (BRDF)
    of rough metal surfaces, bare or under a clear, plane varnish, lit by
    collimated, extended or point sources (docs/model.md in the repository states
    what is computed).

    **Frame and units.** All angles are in degrees, all wavelengths are vacuum
    wavelengths in nanometres, and every BRDF is in sr⁻¹ (`"units": "1/sr"`).
    The mean surface normal is N = +z. The incidence ψ ∈ [0°, 90°] places the
    light at L = (−sin ψ, 0, cos ψ) (pointing towards the light, which lies on
    the −x side); the observation θ ∈ [0°, 90°] and the azimuth φ place the
    viewer at E = (sin θ cos φ, sin θ sin φ, cos θ). φ = 0 is the forward
    (specular) half-plane, so the mirror direction is θ = ψ, φ = 0; φ = 180°
    is the back-scatter side. Brushing strokes run along the azimuth σ
    (`stroke_azimuth_deg`), measured from +x towards +y.

    **Routes.** `GET /` (a web page over the API, with its script
    `GET /page.js` and style sheet `GET /page.css`), `GET /healthz` (liveness), `GET /readyz` (readiness),
    `GET /metrics` (Prometheus), `GET /openapi.yaml`, `GET /v1/metals`,
    `GET /v1/metals/{id}`, `POST /v1/brdf` (spectral BRDF), `POST /v1/color`
    (colour per geometry), `POST /v1/multiangle` (the six geometries of a
    multi-angle spectrophotometer and the flop index),
    `POST /v1/difference` (CIEDE2000 and ΔE*ab of CIELAB pairs),
    `POST /v1/render` (a picture) and `POST /v1/fit` (the scene fitted to
    measurements);
    `GET`/`DELETE /v1/jobs/{id}` and `GET /v1/jobs/{id}/result` for requests
    sent with `Prefer: respond-async`.

    **Colour.** The radiance factor is β = π·BRDF (1 for the perfect
    diffuser); XYZ is scaled so that the perfect diffuser has Y = 100, so
    glossy metal near the mirror direction validly gives Y > 100 and
    L* > 100. /v1/color and /v1/multiangle answer JSON, or CGATS.17 text
    with `?format=cgats` or `Accept: application/x-cgats`, or a CxF3
    document with `?format=cxf` or `Accept: application/xml`.

    **Requests.** Bodies are JSON objects. Unknown members are refused (422
    `invalid_parameter`, naming the allowed ones), and so is a member given
    twice in one object (JSON leaves its meaning open); a member whose value is
    `null` is treated as absent, so its default applies. Every validation
    error names the field at fault (`error.field`, a JSON path such as
    `light.incidence_range_deg` or `geometry[3].observation_deg`) and says
    what is allowed.

    **Every answer** carries `x-request-id` (the client's own, when it sent
    one, else a new UUID; the server's log lines name it) and
    `X-Content-Type-Options: nosniff`. Answers are compressed (gzip, br or
    zstd) when `Accept-Encoding` asks. Browsers may call from any origin
    unless the server is started with `--cors-origin` (the API takes no
    cookies or credentials).

    **Errors.** Every 4xx/5xx response has the body
    `{"error": {"code", "message", "field"?}}` (schema `Error`). A path that
    is not one of the routes below answers 404 `not_found`; a route asked
    with another method answers 405 `method_not_allowed`.
servers:
  - url: http://127.0.0.1:8080
    description: The default bind address of `glint serve` (also `GLINT_BIND`).
tags:
  - name: service
    description: Health and self-description.
  - name: page
    description: The web page at `/` over the API (print preview), and its assets.
  - name: metals
    description: The metal database (optical constants n(λ), κ(λ) with provenance).
  - name: brdf
    description: BRDF evaluation.
  - name: color
    description: Colour of the BRDF (CIE XYZ, CIELAB, sRGB, multi-angle values, colour differences), as JSON or CGATS.17.
  - name: render
    description: Pictures of the varnished metal on an object.
  - name: fit
    description: Fitting a scene to what an instrument measured.

paths:
  /:
    get:
      tags: [page]
      operationId: getPage
      summary: The web page over the API.
      description: |
        A single page for print preview: controls for the scene (material,
        roughness, varnish, model, light, incidence, illuminant, observer) and,
        recomputed as they change, the picture from `POST /v1/render`, the BRDF
        in the plane of incidence (`POST /v1/brdf`), the radiance factor and
        colour at one geometry (`POST /v1/color`), the multi-angle values
        (`POST /v1/multiangle`) and ΔE00 against a target
        (`POST /v1/difference`), with downloads (CGATS, `.npy`, PNG, the
        request as JSON and as a curl command). Compiled into the binary; its
        script and style sheet are `/page.js` and `/page.css`. Open without an
        API key (the page asks for one when `/v1/*` needs it).
      responses:
        '200':
          description: The page's HTML.
          headers:
            Content-Security-Policy:
              description: Scripts, styles and requests from this origin only (no inline script), images also from `blob:` and `data:`; no framing.
              schema:
                type: string
          content:
            text/html:
              schema:
                type: string
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /page.js:
    get:
      tags: [page]
      operationId: getPageScript
      summary: The web page's script.
      description: The script of the page at `/`, as compiled into the binary.
      responses:
        '200':
          description: The script.
          headers:
            Content-Security-Policy:
              description: The page's policy (see `GET /`).
              schema:
                type: string
          content:
            text/javascript:
              schema:
                type: string
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /page.css:
    get:
      tags: [page]
      operationId: getPageStyle
      summary: The web page's style sheet.
      description: The style sheet of the page at `/`, as compiled into the binary.
      responses:
        '200':
          description: The style sheet.
          headers:
            Content-Security-Policy:
              description: The page's policy (see `GET /`).
              schema:
                type: string
          content:
            text/css:
              schema:
                type: string
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /healthz:
    get:
      tags: [service]
      operationId: healthz
      summary: Liveness check.
      description: 'Answers 200 `{"status": "ok"}` while the service is up.'
      responses:
        '200':
          description: The service is up.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
              example:
                status: ok
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /readyz:
    get:
      tags: [service]
      operationId: readyz
      summary: Readiness check.
      description: 'Answers 200 `{"status": "ready"}` while the server accepts traffic, and 503 `{"status": "not_ready"}` while it starts or drains after SIGTERM (a load balancer then sends it nothing new).'
      responses:
        '200':
          description: Ready for traffic.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Readiness'
              example:
                status: ready
        '503':
          description: Starting or draining.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Readiness'
              example:
                status: not_ready
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /metrics:
    get:
      tags: [service]
      operationId: metrics
      summary: Counters, gauges and histograms in the Prometheus text format.
      description: |
        OpenMetrics 1.0 text, for a Prometheus scrape: requests by method,
        route and status (`glint_http_requests_total`), latency by route
        (`glint_http_request_duration_seconds`), requests in flight, compute
        time by route and time waiting for a compute slot by lane
        (`glint_compute_seconds`, `glint_compute_wait_seconds`),
        computations in flight by lane and cancelled by reason, model
        evaluations (`glint_evaluations_total`) and cache lookups by cache
        and outcome (`glint_cache_lookups_total`).
      responses:
        '200':
          description: The metrics.
          content:
            application/openmetrics-text:
              schema:
                type: string
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /openapi.yaml:
    get:
      tags: [service]
      operationId: getOpenApi
      summary: This OpenAPI document.
      description: Serves this document, as compiled into the binary, with `Content-Type application/yaml`.
      responses:
        '200':
          description: The OpenAPI 3.1 document.
          content:
            application/yaml:
              schema:
                type: object
                required: [openapi, info, paths]
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /v1/metals:
    get:
      tags: [metals]
      operationId: listMetals
      summary: List the metals of the database.
      description: |
        Every metal the service knows, in the order of the database index: the
        tables compiled into the binary (from `data/metals/`), plus any added
        or overridden with `glint serve --data DIR`. Any `id` listed here may
        be used as `{"material": {"metal": "<id>"}}` in a request.
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: The metals, in index order.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/MetalList'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /v1/metals/{id}:
    get:
      tags: [metals]
      operationId: getMetal
      summary: One metal with its full n, κ table.
      description: |
        The summary fields of the metal plus its table `wavelengths_nm`, `n`,
        `k`, exactly as the service interpolates it: linearly in wavelength,
        never extrapolated (a requested wavelength outside
        `wavelength_range_nm` is refused with 422 `wavelength_out_of_range`).
      parameters:
        - name: id
          in: path
          required: true
          description: Database id, as listed by GET /v1/metals (lowercase letters, digits, `-`, `_`), e.g. `fe`, `al`, `fe-querry`.
          schema:
            type: string
          example: fe
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: The metal and its table.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/MetalDetail'
        '404':
          $ref: '#/components/responses/UnknownMetal'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /v1/brdf:
    post:
      tags: [brdf]
      operationId: computeBrdf
      summary: Spectral BRDF of a (varnished) metal at a set of geometries.
      description: |
        Evaluates the BRDF (sr⁻¹) of the scene — `material`, `roughness`,
        `varnish`, `light`, `model`, `tolerance`, `precision` — at every
        geometry of `geometry` and every wavelength of `wavelengths_nm`. The
        results keep the order of the request: geometries as listed (or, for a
        scan, incidence outermost and azimuth innermost), one BRDF value per
        wavelength. Every value is finite and ≥ 0.

        **Varnish specular.** With a varnish, the varnish's own mirror
        reflection is a Dirac peak at the mirror direction (θ = ψ, φ = 0) of
        weight R_s = F(ψ_c, n_v(λ)), the unpolarised Fresnel reflectance of
        the air→varnish interface at the geometry's (central) incidence ψ_c.
        It is **not** part of `brdf`; it is reported on its own as
        `varnish_specular` (one R_s per wavelength, for every geometry
        whatever its observation direction). Without a varnish the member is
        absent.

        **Limits** (`Limits::default()`; all are checked before any
        computation starts):

        | limit | value | when exceeded |
        |---|---|---|
        | request body | 4 MiB = 4 194 304 bytes | 413 `request_too_large` |
        | geometries (listed, or the size of the scan's Cartesian product) | 1 000 000 | 413 `request_too_large` |
        | wavelengths (listed, or points of the range) | 4 001 | 413 `request_too_large` |
        | values = geometries × wavelengths | 4 000 000 | 413 `request_too_large` |
        | work = Σ over geometries of the typical quadrature points × wavelengths | 10⁷ × hardware threads × 60 s (1.2 × 10⁹ on 2 threads): what the slowest path computes within the time limit | 413 `request_too_large` |
        | time for the body to arrive | 30 s | 408 `body_timeout` |
        | quadrature budget per geometry | 2 000 Gauss–Kronrod (K15) panels for a 1-D integral; 120 panels per dimension for a 2-D integral | the integral stops, `plan.converged` is false |
        | computing time of one request | 60 s | 503 `compute_timeout` (the computation is cancelled) |
        | waiting for a compute slot (all held by other requests) | 60 s | 503 `overloaded` |

        The typical number of quadrature points grows with the angular spread
        of the source relative to the width 2·m_min of the narrowest lobe:
        collimated light costs 1 evaluation per geometry; wide sources on
        very smooth surfaces cost the most. The `plan` of the response says
        what was computed, what was skipped and why.

        The body is read as JSON whatever its `Content-Type`. The response is
        `application/json`, or, with `?format=npy` or `Accept:
        application/x-npy`, one NumPy `.npy` array (format 1.0, `<f8`, or
        `<f4` where `plan.value_type` is `float32`, C order) of shape (geometries,
        wavelengths) in request order, the wavelengths in the header
        `X-Glint-Wavelengths-Nm` (comma-separated) and the plan as JSON in
        `X-Glint-Plan`; `varnish_specular` is only in the JSON form. Large
        answers (more than 8192 values) are streamed in chunks as the
        client reads them.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/BrdfRequest'
            examples:
              paper-test-case:
                summary: The paper's test case (extended source, 17° incidence, scan in the plane of incidence)
                description: |
                  m = 0.03, n_v = 1.5, metal index 2.29 + 3.37i (iron at 650 nm
                  from the paper's handbook), an extended source spanning
                  incidences 14.2°–19.8° around the central ray at 17°, uniform
                  weighting and the paper's shift approximation, BRDF scanned
                  over θ = 0°…40° in the plane of incidence.
                value:
                  material:
                    n: 2.29
                    k: 3.37
                  roughness:
                    m: 0.03
                  varnish:
                    index: 1.5
                  light:
                    type: extended
                    incidence_range_deg: [14.2, 19.8]
                    weighting: uniform
                    method: shift
                  geometry:
                    incidence_deg: 17
                    observation_deg:
                      start: 0
                      stop: 40
                      step: 1
                    azimuth_deg: 0
                  wavelengths_nm: [650]
              brushed-aluminium:
                summary: Brushed aluminium from the database, collimated light, a list of points, 400–700 nm
                description: |
                  Anisotropic roughness: smooth along the strokes (which run
                  along +x), rougher across them. The mirror direction and two
                  off-specular directions, one in the plane of incidence and one
                  across it.
                value:
                  material:
                    metal: al
                  roughness:
                    m_parallel: 0.02
                    m_perpendicular: 0.08
                    stroke_azimuth_deg: 0
                  light:
                    type: collimated
                  model: physical
                  geometry:
                    - incidence_deg: 45
                      observation_deg: 45
                      azimuth_deg: 0
                    - incidence_deg: 45
                      observation_deg: 40
                      azimuth_deg: 0
                    - incidence_deg: 45
                      observation_deg: 45
                      azimuth_deg: 3
                  wavelengths_nm:
                    start: 400
                    stop: 700
                    step: 10
              tinted-lacquer-and-halftone:
                summary: Aluminium under a yellow-tinted lacquer, with a 40 % cyan halftone and a 30 % opaque white
                description: |
                  The lacquer's absorption is a table of optical depths
                  (strong in the blue, so it tints the metal gold); the
                  values are illustrative, not a measured lacquer. The cyan
                  ink absorbs in the red. The plan lists the four overprints
                  of non-zero area and the lacquer's optical-depth range.
                value:
                  material:
                    metal: al
                  roughness:
                    m: 0.08
                  varnish:
                    index: 1.5
                    layers:
                      - optical_depth:
                          wavelengths_nm: [380, 450, 520, 600, 780]
                          values: [1.4, 0.9, 0.25, 0.05, 0.02]
                  print:
                    inks:
                      - name: white
                        albedo: 0.85
                        coverage: 0.3
                      - name: cyan
                        optical_depth:
                          wavelengths_nm: [380, 500, 600, 700, 780]
                          values: [0.05, 0.1, 0.9, 1.3, 1.1]
                        coverage: 0.4
                  geometry:
                    incidence_deg: 45
                    observation_deg:
                      start: 0
                      stop: 80
                      step: 5
                    azimuth_deg: 0
                  wavelengths_nm:
                    start: 400
                    stop: 700
                    step: 50
              layer-by-thickness:
                summary: One lacquer layer given as an absorption coefficient and a thickness, and one as a transmittance
                value:
                  material:
                    metal: fe
                  roughness:
                    m: 0.05
                  varnish:
                    index: 1.5
                    layers:
                      - alpha_per_um: 0.05
                        thickness_um: 4
                      - internal_transmittance: 0.9
                  geometry:
                    - incidence_deg: 30
                      observation_deg: 30
                      azimuth_deg: 0
                  wavelengths_nm: [550]
              point-source-varnished-iron:
                summary: A point source 500 units above a disc of radius 20, iron under a dispersive (Cauchy) varnish
                description: |
                  The point source sits at the geometry's incidence (45°) and
                  azimuth 0; the observer is at infinity. The varnish index is
                  n_v(λ) = 1.49 + 0.0045/λ² (λ in µm).
                value:
                  material:
                    metal: fe
                  roughness:
                    m: 0.05
                  varnish:
                    index:
                      cauchy:
                        a: 1.49
                        b_um2: 0.0045
                  light:
                    type: point
                    distance: 500
                    sample_radius: 20
                  geometry:
                    incidence_deg: 45
                    observation_deg:
                      start: 35
                      stop: 55
                      step: 5
                  wavelengths_nm: [450, 550, 650]
              custom-nk-table:
                summary: A custom n, κ table sent in the request, the paper's model variant
                description: |
                  The table is interpolated linearly in wavelength; every
                  requested wavelength must lie within its 400–700 nm range.
                value:
                  material:
                    nk:
                      wavelengths_nm: [400, 500, 600, 700]
                      n: [1.6, 1.9, 2.2, 2.5]
                      k: [3.0, 3.2, 3.35, 3.5]
                  roughness:
                    m: 0.1
                  model: paper
                  tolerance: 0.0001
                  precision: exact
                  geometry:
                    - incidence_deg: 30
                      observation_deg: 30
                    - incidence_deg: 30
                      observation_deg: 60
                      azimuth_deg: 180
                  wavelengths_nm: [450, 550, 650]
      parameters:
        - $ref: '#/components/parameters/BrdfFormat'
        - $ref: '#/components/parameters/PreferAsync'
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: The BRDF values and the plan of the computation.
          headers:
            X-Glint-Wavelengths-Nm:
              description: With the npy form only, the wavelengths (nm) of the array's columns, comma-separated.
              schema:
                type: string
            X-Glint-Plan:
              description: With the npy form only, the plan as JSON (non-ASCII characters escaped).
              schema:
                type: string
          content:
            application/x-npy:
              schema:
                type: string
                format: binary
                description: NumPy .npy 1.0, dtype <f8, shape (geometries, wavelengths), C order.
            application/json:
              schema:
                $ref: '#/components/schemas/BrdfResponse'
              example:
                wavelengths_nm: [650.0]
                units: 1/sr
                results:
                  - incidence_deg: 17.0
                    observation_deg: 17.0
                    azimuth_deg: 0.0
                    brdf: [16.027703945042838]
                    varnish_specular: [0.04013530957326078]
                plan:
                  model: physical
                  light: extended
                  geometries: 1
                  wavelengths: 1
                  roughness: isotropic
                  varnish: constant
                  tolerance: 0.0001
                  collimated_geometries: 0
                  skipped_integrals: 0
                  integrated_geometries: 1
                  quadrature_points: 60
                  fresnel_shared_geometries: 0
                  max_estimated_rel_error: 8.312280000419155e-17
                  converged: true
                  lobe_width_deg: 3.437746770784939
                  skip_rule: an integral is replaced by the central ray when the source's angular spread is below a quarter of the lobe width 2·m_min and the BRDF at the source's edges agrees with the central ray to half the tolerance at every wavelength
                  evaluation: per_geometry
                  precision: exact
                  compute_ms: 0.26245
        '202':
          $ref: '#/components/responses/JobAccepted'
        '400':
          $ref: '#/components/responses/InvalidJson'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '408':
          $ref: '#/components/responses/BodyTimeout'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

  /v1/color:
    post:
      tags: [color]
      operationId: computeColor
      summary: Colour (CIE XYZ, CIELAB, LCh, sRGB) of a (varnished) metal at a set of geometries.
      description: |
        Evaluates the scene (`material`, `roughness`, `varnish`, `light`,
        `model`, `tolerance`, `precision`, exactly as for POST /v1/brdf) at
        every geometry of `geometry` and every wavelength of the colour grid
        `wavelengths_nm`, and reduces each spectrum to a colour under
        `illuminant` and `observer`. The results keep the order of the
        request (a scan expanded incidence outermost, azimuth innermost).

        **Radiance factor.** β(λ) = π·BRDF(λ): the perfect (Lambertian,
        lossless) diffuser has β ≡ 1 and the tristimulus values are scaled so
        that it has Y = 100 (`white_xyz`). CIELAB and LCh are taken relative
        to `white_xyz`. Near the mirror direction a glossy metal reflects far
        more towards the observer than the diffuser does, so β > 1 and
        **Y > 100, L* > 100 are valid results there, not errors**; only the
        sRGB encoding clips. The varnish's own mirror reflection (the Dirac
        peak reported as `varnish_specular` by /v1/brdf) is not part of the
        BRDF and so not part of the colour.

        **Tristimulus values** (`method`):
        * `integrate` (default): β at the grid's wavelengths is interpolated
          linearly onto the 1 nm grid over [start, stop] of the colour grid,
          and X = 100 · Σ S(λ) x̄(λ) β(λ) / Σ S(λ) ȳ(λ) over that 1 nm grid
          (likewise Y, Z), with the CIE 15:2018 1 nm tables of the observer
          and illuminant (380–780 nm). The sums run over [start, stop] only,
          for the sample and for the white alike. Any ascending grid of at
          least two wavelengths within 380–780 nm is allowed.
        * `astm-e308`: the ASTM E308 weighting factors for a 10 nm or 20 nm
          interval (derived from the 1 nm tables as ASTM E2022 prescribes).
          The grid must be regular, of step exactly 10 or 20 nm, and start
          at 380 + k·step nm (e.g. 380, 390, …, 780 or 400, 420, …, 700); a
          range narrower than 380–780 nm gets E308's truncation rule (the
          weights of the unmeasured wavelengths are added to the first and
          last samples). A custom illuminant must then cover all of
          380–780 nm.

        **Skipped wavelengths.** Unless `include_spectrum` is true, the
        wavelengths whose illuminant × observer weights are negligible are
        not evaluated: the smallest weights are dropped as long as together
        they change each of X, Y, Z by at most a tenth of `tolerance`
        (relative to the white, for a spectrally flat β). They are listed in
        `plan.skipped_wavelengths_nm`; `plan.wavelengths` counts the
        wavelengths actually evaluated. With `include_spectrum` every
        wavelength of the grid is evaluated and `radiance_factor` is
        returned.

        **sRGB** (IEC 61966-2-1): XYZ/100, Bradford-adapted from the
        illuminant's white (`white_xyz`) to the D65 white of sRGB, the
        standard matrix to linear RGB (`srgb_linear`, unclipped; a highlight
        gives components > 1), then each component clipped to [0, 1] and
        encoded with the sRGB transfer function (`srgb`, `srgb_hex`).
        `in_gamut` says whether the linear components all lay in [0, 1],
        within 2·10⁻⁴ (the standard's four-decimal matrix maps the white
        itself to within 1.6·10⁻⁴ of 1).

        **Formats.** The response is JSON by default. CGATS.17 text
        (`application/x-cgats; charset=utf-8`), as read by print-workflow
        tools, is served when the query has `format=cgats` or, without a
        `format` parameter, when the `Accept` header prefers
        `application/x-cgats` (by q-value, RFC 9110; ties and headers that
        accept neither give JSON). A CxF3 document (`application/xml;
        charset=utf-8`; the X-Rite core schema 3.0.018, namespace
        `http://colorexchangeformat.com/CxF3-core`) is served for
        `format=cxf` or an `Accept` that prefers `application/xml`.
        `?format=json|cgats|cxf` wins over `Accept`; any other `format` value
        is 422 `invalid_parameter` (field `format`). The CGATS.17 and CxF3
        layouts are described with the 200 response below.

        **CxF3.** The spectrum is always evaluated for a CxF answer (every
        wavelength, as with `include_spectrum`), so its values equal the
        JSON answer with `include_spectrum: true`. Its grid must be one CxF3
        allows — a whole start within 360–400 nm, an even step of 1, 2, 5,
        10 or 20 nm — or the request is 422 `invalid_parameter` on
        `wavelengths_nm` (never resampled); without `wavelengths_nm` it is
        380–780 nm at 2 nm (10 nm for `astm-e308`). At most 10 000
        geometries (413 beyond), and under a custom SPD, which every
        ColorSpecification repeats, at most 4 000 000 SPD points in all.

        The limits are those of POST /v1/brdf (geometries, wavelengths,
        values, work, 60 s), applied to the wavelengths evaluated. The body
        is read as JSON whatever its `Content-Type`.
      parameters:
        - $ref: '#/components/parameters/Format'
        - $ref: '#/components/parameters/PreferAsync'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ColorRequest'
            examples:
              gold-defaults:
                summary: Gold at the mirror direction and at the normal, every colour setting defaulted
                description: |
                  D50, CIE 1931 2°, `integrate` on the default grid 380–780 nm
                  every 4 nm. At the mirror direction (45°/45°) Y and L* far
                  exceed 100; at the normal (45°/0°) a lobe this narrow sends
                  almost nothing, so the colour is black.
                value:
                  material:
                    metal: au
                  roughness:
                    m: 0.1
                  geometry:
                    - incidence_deg: 45
                      observation_deg: 45
                    - incidence_deg: 45
                      observation_deg: 0
              brushed-aluminium-varnished-d65:
                summary: Brushed aluminium under a varnish, D65, CIE 1964 10°, ASTM E308, with the spectrum
                value:
                  material:
                    metal: al
                  roughness:
                    m_parallel: 0.05
                    m_perpendicular: 0.2
                    stroke_azimuth_deg: 0
                  varnish:
                    index: 1.5
                  illuminant: D65
                  observer: CIE1964_10
                  method: astm-e308
                  wavelengths_nm:
                    start: 380
                    stop: 780
                    step: 10
                  include_spectrum: true
                  geometry:
                    - incidence_deg: 45
                      observation_deg: 40
                      azimuth_deg: 0
                    - incidence_deg: 45
                      observation_deg: 30
                      azimuth_deg: 0
              gold-lacquer-on-tinplate-with-white:
                summary: A yellow-lacquered tin-free steel can with a full opaque white base coat on half of it, D50
                description: |
                  Half the area is white base coat (opaque, Lambertian, seen
                  through the lacquer), half the bare steel under the
                  lacquer. The lacquer table is illustrative: Glint ships no
                  lacquer data.
                value:
                  material:
                    metal: cr
                  roughness:
                    m: 0.1
                  varnish:
                    index: 1.5
                    layers:
                      - optical_depth:
                          wavelengths_nm: [360, 450, 520, 600, 830]
                          values: [1.6, 0.9, 0.25, 0.05, 0.02]
                  print:
                    inks:
                      - name: white
                        albedo: 0.85
                        coverage: 0.5
                  geometry:
                    - incidence_deg: 45
                      observation_deg: 0
                      azimuth_deg: 0
                    - incidence_deg: 45
                      observation_deg: 40
                      azimuth_deg: 0
              custom-illuminant:
                summary: Copper under a measured lamp SPD (20 nm samples covering 380–780 nm), scanned from the normal to 60°
                description: |
                  The SPD (illustrative values of a white LED: a blue peak near
                  460 nm and a broad phosphor band) is interpolated linearly
                  onto 1 nm; it must cover the colour range. The response names
                  the illuminant `custom`.
                value:
                  material:
                    metal: cu
                  roughness:
                    m: 0.15
                  illuminant:
                    wavelengths_nm: [380, 400, 420, 440, 460, 480, 500, 520, 540, 560, 580, 600, 620, 640, 660, 680, 700, 720, 740, 760, 780]
                    values: [1, 3, 12, 40, 75, 35, 30, 45, 62, 75, 82, 84, 80, 70, 56, 42, 30, 20, 13, 8, 5]
                  geometry:
                    incidence_deg: 45
                    observation_deg:
                      start: 0
                      stop: 60
                      step: 15
                    azimuth_deg: 0
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: |
            The colour of every geometry, as JSON (`ColorResponse`), as
            CGATS.17 text or as a CxF3 document.

            **CxF3 layout** (`application/xml; charset=utf-8`, valid against
            the CxF3 core schema 3.0.018): `FileInformation` (Creator
            "Glint <version>", CreationDate in UTC, Description, Comment, Tags
            `illuminant`, `observer`, `method` with the API's names); one
            `Object` per geometry in request order (ObjectType `Standard`, Id
            `object-N`, Name `ψ/θ/φ`) whose `ColorValues` hold
            `ReflectanceSpectrum` (β, 1.0 = the perfect diffuser, `StartWL`),
            `ColorCIELab` and `ColorCIEXYZ`, all referring to the Object's
            `ColorSpecification` `spec-N`: `TristimulusSpec` (`Illuminant`
            D50, … with X, Y, Z = `white_xyz`, or a `CustomIlluminant` of the
            SPD's points scaled to peak 1; `Observer` `2_Degree` or
            `10_Degree`; `Method` `E308_1nm` for `integrate`, `E308_Table5`
            for `astm-e308`) and `MeasurementSpec` (`Spectrum_Reflectance`,
            `GeometryChoice/MultiAngle/BRDFAngle` with IlluminationAngle ψ,
            Aspecular γ = ψ − θ (φ = 0) or ψ + θ (φ = ±180°) and Azimuth 0, or
            out of the plane γ = ψ − θ and Azimuth φ; `WavelengthRange`).
            Numbers are the shortest decimals of the JSON answer's f64s. A
            spectrum with a value outside the schema's reflectance range
            (−0.1 < R < 3.0; β exceeds it near the mirror direction) is left
            out of ColorValues; the Object says so in its `Comment` and the
            spectrum is in `CustomResources/OutOfRangeValues` in the
            namespace `urn:glint:cxf:1` (likewise an L* or XYZ below 0).

            **CGATS.17 layout** (`application/x-cgats; charset=utf-8`): the
            identifier line `CGATS.17`; header keywords, values quoted:
            `ORIGINATOR` ("Glint <version>"), `CREATED` (UTC,
            `YYYY-MM-DDThh:mm:ssZ`), `DESCRIPTOR`, then `ILLUMINATION_NAME`
            (D50, …, or `custom`), `OBSERVER_ANGLE` (`2` or `10`) and
            `WEIGHTING_FUNCTION` (`integrate, 1 nm` or `ASTM E308`), each of
            these non-standard keywords declared first with a `KEYWORD` line.
            Then `NUMBER_OF_FIELDS`, the data format between
            `BEGIN_DATA_FORMAT` and `END_DATA_FORMAT` — `SAMPLE_ID SAMPLE_NAME
            INCIDENCE_DEG OBSERVATION_DEG AZIMUTH_DEG XYZ_X XYZ_Y XYZ_Z LAB_L
            LAB_A LAB_B` — then `NUMBER_OF_SETS` and one data set per result
            between `BEGIN_DATA` and `END_DATA`, in request order: SAMPLE_ID
            1, 2, …, SAMPLE_NAME `"ψ/θ/φ"` (e.g. `"45/0/0"`), numbers with 6
            decimals. With `include_spectrum`, the keywords `SPECTRAL_BANDS`
            (the number of wavelengths), `SPECTRAL_START_NM`,
            `SPECTRAL_END_NM` and `SPECTRAL_NORM` "100" are added and the
            fields `SPECTRAL_NM_380`, `SPECTRAL_NM_390`, … (the wavelength
            rounded to whole nm, three digits; two decimals for sub-nm grids)
            follow LAB_B: the radiance factor in percent (100 β; 100 is the
            perfect diffuser).

            (The JSON example below was computed on a 10 nm grid.)
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ColorResponse'
              example:
                illuminant: D50
                observer: CIE1931_2
                method: integrate
                white_xyz: [96.42149427216233, 100.00000000000003, 82.50173865757395]
                wavelength_grid: {start_nm: 380.0, stop_nm: 780.0, count: 41}
                results:
                  - incidence_deg: 45.0
                    observation_deg: 45.0
                    azimuth_deg: 0.0
                    xyz: [3954.906357100286, 3899.7033404840436, 1757.9144703779607]
                    lab: [377.3705527711854, 28.78210589037833, 123.75914789882545]
                    lch: [377.3705527711854, 127.06193886498153, 76.90770782582794]
                    srgb: [0.9999999999999999, 0.9999999999999999, 0.9999999999999999]
                    srgb_hex: '#ffffff'
                    srgb_linear: [52.25544244847798, 36.60818303866429, 18.62694047257456]
                    in_gamut: false
                  - incidence_deg: 45.0
                    observation_deg: 0.0
                    azimuth_deg: 0.0
                    xyz: [0.00013588801185613602, 0.00013388689989962243, 5.93397370994197e-05]
                    lab: [0.0012093954080185654, 0.00027427286204695367, 0.0009649923933541249]
                    lch: [0.0012093954080185654, 0.0010032128000014501, 74.13364031724608]
                    srgb: [2.3286456656556787e-05, 1.6220794119599137e-05, 8.079320939692863e-06]
                    srgb_hex: '#000000'
                    srgb_linear: [1.8023573263588844e-06, 1.255479421021605e-06, 6.253344380567232e-07]
                    in_gamut: true
                plan:
                  model: physical
                  light: collimated
                  geometries: 2
                  wavelengths: 39
                  roughness: isotropic
                  varnish: none
                  tolerance: 0.0001
                  collimated_geometries: 2
                  skipped_integrals: 0
                  integrated_geometries: 0
                  quadrature_points: 2
                  fresnel_shared_geometries: 0
                  max_estimated_rel_error: 0.0
                  converged: true
                  lobe_width_deg: 11.459155902616466
                  evaluation: batch
                  precision: exact
                  compute_ms: 0.554327
                  skipped_wavelengths_nm: [770.0, 780.0]
                  skipped_wavelengths_reason: their illuminant × observer weights change X, Y and Z by less than a tenth of the tolerance, relative to the white
            application/x-cgats:
              schema:
                type: string
                description: CGATS.17 text (UTF-8), laid out as described above.
              example: |
                CGATS.17
                ORIGINATOR "Glint 0.1.0"
                CREATED "2026-12-14T07:02:15Z"
                DESCRIPTOR "Glint /v1/color: colour of the scene per geometry (Y = 100 for the perfect diffuser)"
                KEYWORD "ILLUMINATION_NAME"
                ILLUMINATION_NAME "D50"
                KEYWORD "OBSERVER_ANGLE"
                OBSERVER_ANGLE "2"
                KEYWORD "WEIGHTING_FUNCTION"
                WEIGHTING_FUNCTION "integrate, 1 nm"
                NUMBER_OF_FIELDS 11
                BEGIN_DATA_FORMAT
                SAMPLE_ID SAMPLE_NAME INCIDENCE_DEG OBSERVATION_DEG AZIMUTH_DEG XYZ_X XYZ_Y XYZ_Z LAB_L LAB_A LAB_B
                END_DATA_FORMAT
                NUMBER_OF_SETS 2
                BEGIN_DATA
                1 "45/45/0" 45.000000 45.000000 0.000000 3954.906357 3899.703340 1757.914470 377.370553 28.782106 123.759148
                2 "45/0/0" 45.000000 0.000000 0.000000 0.000136 0.000134 0.000059 0.001209 0.000274 0.000965
                END_DATA
            application/xml:
              schema:
                type: string
                description: A CxF3 document (UTF-8), laid out as described above.
              example: |
                <?xml version="1.0" encoding="UTF-8"?>
                <cc:CxF xmlns:cc="http://colorexchangeformat.com/CxF3-core">
                  <cc:FileInformation>
                    <cc:Creator>Glint 0.1.0</cc:Creator>
                    <cc:CreationDate>2026-12-17T07:34:53Z</cc:CreationDate>
                    <cc:Description>Glint /v1/color: colour of the scene per geometry</cc:Description>
                    <cc:Comment>Computed by the Glint model, not measured. Spectra are radiance factors beta = pi * BRDF (1.0 = the perfect diffuser: the CxF3 reflectance factor); XYZ has Y = 100 for the perfect diffuser; CIELAB is relative to the white of the illuminant (the X, Y, Z of the Illuminant element).</cc:Comment>
                    <cc:Tag Name="illuminant" Value="D50"/>
                    <cc:Tag Name="observer" Value="CIE1931_2"/>
                    <cc:Tag Name="method" Value="integrate"/>
                  </cc:FileInformation>
                  <cc:Resources>
                    <cc:ObjectCollection>
                      <cc:Object ObjectType="Standard" Name="45/40/0" Id="object-1">
                        <cc:CreationDate>2026-12-17T07:34:53Z</cc:CreationDate>
                        <cc:ColorValues>
                          <cc:ReflectanceSpectrum ColorSpecification="spec-1" StartWL="380">0.8262042618165988 0.8378793448766867 0.8436095847390744 0.8472817820168705 0.8508611211487195 0.8975857181900739 1.0938883360318425 1.5722170738017884 1.8955630331421351 2.134621465915714 2.310704620460325 2.4187444063701786 2.5021503418813893 2.55813337396577 2.60561100113595 2.6204646261711324 2.6336065461495006 2.639866712128319 2.644120034172477 2.647738651875322 2.6498466075287515</cc:ReflectanceSpectrum>
                          <cc:ColorCIELab ColorSpecification="spec-1">
                            <cc:L>130.42830601567485</cc:L>
                            <cc:A>13.277037225627563</cc:A>
                            <cc:B>59.619753131767354</cc:B>
                          </cc:ColorCIELab>
                          <cc:ColorCIEXYZ ColorSpecification="spec-1">
                            <cc:X>206.44208096856474</cc:X>
                            <cc:Y>201.14125098842476</cc:Y>
                            <cc:Z>73.95775055622664</cc:Z>
                          </cc:ColorCIEXYZ>
                        </cc:ColorValues>
                        <cc:TagCollection Name="Glint geometry">
                          <cc:Tag Name="incidence_deg" Value="45"/>
                          <cc:Tag Name="observation_deg" Value="40"/>
                          <cc:Tag Name="azimuth_deg" Value="0"/>
                        </cc:TagCollection>
                      </cc:Object>
                    </cc:ObjectCollection>
                    <cc:ColorSpecificationCollection>
                      <cc:ColorSpecification Id="spec-1">
                        <cc:TristimulusSpec>
                          <cc:Illuminant X="96.42149427216228" Y="100.00000000000003" Z="82.50173865757398">D50</cc:Illuminant>
                          <cc:Observer>2_Degree</cc:Observer>
                          <cc:Method>E308_1nm</cc:Method>
                        </cc:TristimulusSpec>
                        <cc:MeasurementSpec>
                          <cc:MeasurementType>Spectrum_Reflectance</cc:MeasurementType>
                          <cc:GeometryChoice>
                            <cc:MultiAngle>
                              <cc:BRDFAngle Notation="45as5">
                                <cc:IlluminationAngle>45</cc:IlluminationAngle>
                                <cc:Aspecular>5</cc:Aspecular>
                                <cc:Azimuth>0</cc:Azimuth>
                              </cc:BRDFAngle>
                            </cc:MultiAngle>
                          </cc:GeometryChoice>
                          <cc:WavelengthRange StartWL="380" Increment="20"/>
                        </cc:MeasurementSpec>
                      </cc:ColorSpecification>
                    </cc:ColorSpecificationCollection>
                  </cc:Resources>
                </cc:CxF>
        '202':
          $ref: '#/components/responses/JobAccepted'
        '400':
          $ref: '#/components/responses/InvalidJson'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '408':
          $ref: '#/components/responses/BodyTimeout'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/ColorUnprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

  /v1/multiangle:
    post:
      tags: [color]
      operationId: computeMultiangle
      summary: Multi-angle colour and flop index, as a multi-angle spectrophotometer reports them for metallic inks.
      description: |
        The scene (as for POST /v1/color, without `geometry` and
        `include_spectrum`) is evaluated at the six fixed geometries of a
        multi-angle spectrophotometer: incidence 45°, aspecular angles
        γ = −15°, 15°, 25°, 45°, 75°, 110°, measured in the plane of incidence
        from the mirror direction towards the light. The observation is the
        signed angle 45° − γ: θ = |45 − γ|, φ = 0 when 45 − γ ≥ 0, else
        φ = 180° (γ = −15° → θ 60°, φ 0; 15° → 30°, 0; 25° → 20°, 0; 45° → 0°,
        0; 75° → 30°, 180°; 110° → 65°, 180°).

        The colour of each geometry is computed exactly as by POST /v1/color
        (`illuminant`, `observer`, `wavelengths_nm`, `method`, the skipped
        wavelengths listed in the plan), and the flop index is

        FI = 2.69 · (L*₁₅ − L*₁₁₀)^1.11 / (L*₄₅)^0.86

        (X-Rite). It is `null` when undefined — L*₁₅ < L*₁₁₀ (no flop: the
        power of a negative number) or L*₄₅ ≤ 0 (e.g. a surface so smooth
        that nothing reaches any of the six directions) — and
        `flop_index_note` then says why.

        Formats as for POST /v1/color: JSON by default, CGATS.17 with
        `?format=cgats` or `Accept: application/x-cgats`, CxF3 with
        `?format=cxf` or `Accept: application/xml` (`format` wins; another
        value is 422). A CxF answer evaluates every wavelength (it carries
        the spectrum), so its values may differ from the JSON answer's, which
        skips negligible wavelengths, by less than a tenth of the tolerance
        relative to the white; its grid rules are those of POST /v1/color.
      parameters:
        - $ref: '#/components/parameters/Format'
        - $ref: '#/components/parameters/PreferAsync'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/MultiangleRequest'
            examples:
              aluminium-under-varnish:
                summary: Rough aluminium (m = 0.3) under a varnish of index 1.5, every colour setting defaulted
                value:
                  material:
                    metal: al
                  roughness:
                    m: 0.3
                  varnish:
                    index: 1.5
              gold-d65-10deg-e308:
                summary: Gold (m = 0.2) under D65, CIE 1964 10°, ASTM E308 at 20 nm
                value:
                  material:
                    metal: au
                  roughness:
                    m: 0.2
                  illuminant: D65
                  observer: CIE1964_10
                  method: astm-e308
                  wavelengths_nm:
                    start: 380
                    stop: 780
                    step: 20
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: |
            The six multi-angle colours and the flop index, as JSON
            (`MultiangleResponse`), as CGATS.17 text or as a CxF3 document.

            **CxF3 layout**: as for POST /v1/color, with six Objects named
            `45as-15`, `45as15`, … whose BRDFAngles have IlluminationAngle
            45, Aspecular γ and Azimuth 0 (Notation = the name), and the flop
            index as the FileInformation Tag `FlopIndex` (or `undefined`).

            **CGATS.17 layout**: as for POST /v1/color (ORIGINATOR, CREATED,
            DESCRIPTOR, ILLUMINATION_NAME, OBSERVER_ANGLE,
            WEIGHTING_FUNCTION), plus the keyword `FLOP_INDEX` (4 decimals,
            or `undefined`), declared with `KEYWORD` like the other
            non-standard keywords. Fields `SAMPLE_ID SAMPLE_NAME
            ASPECULAR_DEG INCIDENCE_DEG OBSERVATION_DEG AZIMUTH_DEG XYZ_X
            XYZ_Y XYZ_Z LAB_L LAB_A LAB_B`; six data sets in the order of the
            aspecular angles, SAMPLE_NAME `"45as<γ>"` (e.g. `"45as-15"`).
            (The JSON example below was computed on a 10 nm grid.)
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/MultiangleResponse'
              example:
                illuminant: D50
                observer: CIE1931_2
                method: integrate
                white_xyz: [96.42149427216233, 100.00000000000003, 82.50173865757395]
                wavelength_grid: {start_nm: 380.0, stop_nm: 780.0, count: 41}
                incidence_deg: 45.0
                flop_index: 8.402827537765692
                results:
                  - {aspecular_deg: -15.0, observation_deg: 60.0, azimuth_deg: 0.0, lab: [109.08911226829272, -0.47830134783610756, -0.9255579710700346], lch: [109.08911226829272, 1.041839592813172, 242.67139889797812], xyz: [120.58745431699265, 125.3962542128045, 104.791742981822], srgb_hex: '#ffffff'}
                  - {aspecular_deg: 15.0, observation_deg: 30.0, azimuth_deg: 0.0, lab: [104.63715940734505, -0.457601422631404, -0.8816851894472233], lch: [104.63715940734505, 0.9933618853594448, 242.5703388160934], xyz: [108.16733370533903, 112.47845436377494, 93.9817771774847], srgb_hex: '#ffffff'}
                  - {aspecular_deg: 25.0, observation_deg: 20.0, azimuth_deg: 0.0, lab: [99.30688426309686, -0.4367260843886611, -0.8408162026259935], lch: [99.30688426309686, 0.9474711390769894, 242.55230539459023], xyz: [94.45397749940037, 98.2181486423934, 82.06416926907646], srgb_hex: '#fcfdff'}
                  - {aspecular_deg: 45.0, observation_deg: 0.0, azimuth_deg: 0.0, lab: [83.42213551604017, -0.3760038135795507, -0.7233775674629905], lch: [83.42213551604017, 0.8152631311024919, 242.5350784863557], xyz: [60.54879452899755, 62.96153303775458, 52.604750244121156], srgb_hex: '#cfd0d1'}
                  - {aspecular_deg: 75.0, observation_deg: 30.0, azimuth_deg: 180.0, lab: [51.25131783525292, -0.2542392701340157, -0.4890306213922724], lch: [51.25131783525292, 0.5511701689474758, 242.53079341254733], xyz: [18.739546528890127, 19.486257153088197, 16.28077181070884], srgb_hex: '#797a7b'}
                  - {aspecular_deg: 110.0, observation_deg: 65.0, azimuth_deg: 180.0, lab: [18.693905320008454, -0.13115815800920916, -0.2522835081974817], lch: [18.693905320008454, 0.2843403434632474, 242.53080053396738], xyz: [2.5728605404761575, 2.675380758031796, 2.2352811940172694], srgb_hex: '#2d2e2e'}
                plan:
                  model: physical
                  light: collimated
                  geometries: 6
                  wavelengths: 39
                  roughness: isotropic
                  varnish: constant
                  tolerance: 0.0001
                  collimated_geometries: 6
                  skipped_integrals: 0
                  integrated_geometries: 0
                  quadrature_points: 6
                  fresnel_shared_geometries: 0
                  max_estimated_rel_error: 0.0
                  converged: true
                  lobe_width_deg: 34.37746770784939
                  evaluation: per_geometry
                  precision: exact
                  compute_ms: 0.236988
                  skipped_wavelengths_nm: [770.0, 780.0]
                  skipped_wavelengths_reason: their illuminant × observer weights change X, Y and Z by less than a tenth of the tolerance, relative to the white
            application/x-cgats:
              schema:
                type: string
                description: CGATS.17 text (UTF-8), laid out as described above.
              example: |
                CGATS.17
                ORIGINATOR "Glint 0.1.0"
                CREATED "2026-12-14T07:02:30Z"
                DESCRIPTOR "Glint /v1/multiangle: 45° incidence, aspecular angles -15, 15, 25, 45, 75, 110"
                KEYWORD "ILLUMINATION_NAME"
                ILLUMINATION_NAME "D50"
                KEYWORD "OBSERVER_ANGLE"
                OBSERVER_ANGLE "2"
                KEYWORD "WEIGHTING_FUNCTION"
                WEIGHTING_FUNCTION "integrate, 1 nm"
                KEYWORD "FLOP_INDEX"
                FLOP_INDEX "8.4028"
                NUMBER_OF_FIELDS 12
                BEGIN_DATA_FORMAT
                SAMPLE_ID SAMPLE_NAME ASPECULAR_DEG INCIDENCE_DEG OBSERVATION_DEG AZIMUTH_DEG XYZ_X XYZ_Y XYZ_Z LAB_L LAB_A LAB_B
                END_DATA_FORMAT
                NUMBER_OF_SETS 6
                BEGIN_DATA
                1 "45as-15" -15.000000 45.000000 60.000000 0.000000 120.587454 125.396254 104.791743 109.089112 -0.478301 -0.925558
                2 "45as15" 15.000000 45.000000 30.000000 0.000000 108.167334 112.478454 93.981777 104.637159 -0.457601 -0.881685
                3 "45as25" 25.000000 45.000000 20.000000 0.000000 94.453977 98.218149 82.064169 99.306884 -0.436726 -0.840816
                4 "45as45" 45.000000 45.000000 0.000000 0.000000 60.548795 62.961533 52.604750 83.422136 -0.376004 -0.723378
                5 "45as75" 75.000000 45.000000 30.000000 180.000000 18.739547 19.486257 16.280772 51.251318 -0.254239 -0.489031
                6 "45as110" 110.000000 45.000000 65.000000 180.000000 2.572861 2.675381 2.235281 18.693905 -0.131158 -0.252284
                END_DATA
            application/xml:
              schema:
                type: string
                description: A CxF3 document (UTF-8), laid out as described above (the example is abridged).
              example: |
                <?xml version="1.0" encoding="UTF-8"?>
                <cc:CxF xmlns:cc="http://colorexchangeformat.com/CxF3-core">
                  <cc:FileInformation>
                    <cc:Creator>Glint 0.1.0</cc:Creator>
                    <cc:CreationDate>2026-12-17T07:34:56Z</cc:CreationDate>
                    <cc:Description>Glint /v1/multiangle: 45 degree incidence, aspecular angles -15, 15, 25, 45, 75, 110</cc:Description>
                    <cc:Comment>Computed by the Glint model, not measured. Spectra are radiance factors beta = pi * BRDF (1.0 = the perfect diffuser: the CxF3 reflectance factor); XYZ has Y = 100 for the perfect diffuser; CIELAB is relative to the white of the illuminant (the X, Y, Z of the Illuminant element).</cc:Comment>
                    <cc:Tag Name="FlopIndex" Value="8.402829725486285"/>
                    <cc:Tag Name="illuminant" Value="D50"/>
                    <cc:Tag Name="observer" Value="CIE1931_2"/>
                    <cc:Tag Name="method" Value="integrate"/>
                  </cc:FileInformation>
                  <cc:Resources>
                    <cc:ObjectCollection>
                      <cc:Object ObjectType="Standard" Name="45as-15" Id="object-1">
                        <cc:CreationDate>2026-12-17T07:34:56Z</cc:CreationDate>
                        <cc:ColorValues>
                          <cc:ReflectanceSpectrum ColorSpecification="spec-1" StartWL="380">1.2788730302084066 1.2786390864511312 1.2784174931054182 …</cc:ReflectanceSpectrum>
                          <cc:ColorCIELab ColorSpecification="spec-1">
                            <cc:L>109.08949288776576</cc:L>
                            <cc:A>-0.4781103981398305</cc:A>
                            <cc:B>-0.9256569361503431</cc:B>
                          </cc:ColorCIELab>
                          <cc:ColorCIEXYZ ColorSpecification="spec-1">
                            <cc:X>120.5886842961448</cc:X>
                            <cc:Y>125.39739887840877</cc:Y>
                            <cc:Z>104.79283911592526</cc:Z>
                          </cc:ColorCIEXYZ>
                        </cc:ColorValues>
                        <cc:TagCollection Name="Glint geometry">
                          <cc:Tag Name="incidence_deg" Value="45"/>
                          <cc:Tag Name="observation_deg" Value="60"/>
                          <cc:Tag Name="azimuth_deg" Value="0"/>
                        </cc:TagCollection>
                      </cc:Object>
                      … five more Objects, then the ColorSpecificationCollection …
        '202':
          $ref: '#/components/responses/JobAccepted'
        '400':
          $ref: '#/components/responses/InvalidJson'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '408':
          $ref: '#/components/responses/BodyTimeout'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/ColorUnprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

  /v1/jobs/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJob
      summary: The state of a job.
      description: |
        A `/v1/brdf`, `/v1/color` or `/v1/multiangle` request sent with
        `Prefer: respond-async` is validated (errors are answered at once,
        as without the header), then answered 202 with the job's URL in
        `Location` and `Preference-Applied: respond-async`, and computed in
        the background with a 30-minute time limit and 30 times the work a
        request may ask for. This answers its state, the fraction done
        (geometries evaluated; 0 until the end for colour jobs) and an
        estimate of the seconds left.

        Jobs live in the memory of the replica that accepted them: behind a
        load balancer, use session affinity or poll the replica that answered.
        A replica holds at most 64 jobs (when full, a new job makes the
        oldest finished one be forgotten; only 64 running jobs refuse a new
        one, 503) and 256 MiB of results (the oldest finished results are
        forgotten first); a finished job is forgotten
        15 minutes after it finished, and every job is lost when the server
        restarts.
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: The job's state.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobStatus'
              example:
                id: 3f9a0c4b1d2e5f60718293a4b5c6d7e8
                route: /v1/brdf
                state: running
                progress: 0.42
                elapsed_s: 3.1
                eta_s: 4.3
        '404':
          $ref: '#/components/responses/UnknownJob'
        '422':
          description: '`invalid_parameter` (`field` = `id`): the id is not 32 lowercase hexadecimal digits.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
    delete:
      tags: [jobs]
      operationId: deleteJob
      summary: Cancel a job and forget it.
      description: Stops the job's computation if it still runs, and forgets its result.
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '204':
          description: Cancelled and forgotten.
        '404':
          $ref: '#/components/responses/UnknownJob'
        '422':
          description: '`invalid_parameter` (`field` = `id`): the id is not 32 lowercase hexadecimal digits.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'

  /v1/jobs/{id}/result:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJobResult
      summary: The answer of a finished job.
      description: |
        The answer the request would have had without `Prefer: respond-async`,
        in the format it negotiated (`?format=` or `Accept`: JSON, `.npy`,
        CGATS or CxF3), once the job has succeeded. While it runs: 409 `job_running`.
        When it failed: its error, with the status the request would have had.
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: The answer (see the endpoint of the job's request).
          content:
            application/json:
              schema:
                type: object
            application/x-npy:
              schema:
                type: string
                format: binary
            application/x-cgats:
              schema:
                type: string
            application/xml:
              schema:
                type: string
        '404':
          $ref: '#/components/responses/UnknownJob'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '409':
          description: '`job_running`: the job has not finished; `GET /v1/jobs/{id}` says when it has.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

  /v1/render:
    post:
      tags: [render]
      operationId: render
      summary: A physically computed, noise-free picture of the varnished metal on a plate, a can or a sphere.
      description: |
        The scene of /v1/brdf (material, roughness, varnish with its layers,
        print, model, tolerance, precision) on an object in a world frame,
        seen by a camera under a list of lights.

        **Evaluation.** Each pixel's stratified samples are camera rays; where
        one meets the object, the surface's tangent frame (N the outward
        normal, T the object's tangent — a plate's `tangent`, a can's axis on
        its side, and on the lids and a sphere the world axis nearest to
        +z, made tangent — and B = N × T) is turned about N until the light
        lies on the model's −x side, so that each (sample, light) is one
        evaluation of the model at (ψ, θ, φ, σ), σ being the strokes'
        azimuth `roughness.stroke_azimuth_deg`, measured in the tangent frame
        from T towards B (on a can: 0 = axial, 90 = circumferential). Its
        spectrum on the colour grid of /v1/color (380–780 nm, 4 nm; 2 nm
        when a light is F11 or a custom SPD) gives
        XYZ = irradiance · cos ψ · Σ_λ w_λ π f(λ), with the tristimulus
        weights w of the light's illuminant and the `observer`: a white
        Lambertian surface facing a light of irradiance 1 has Y = 100, and a
        pixel lit by one directional light has XYZ = irradiance · cos ψ ·
        (the XYZ /v1/color gives at the pixel's geometry). (Sample, light)
        pairs of the same geometry to the bit are evaluated once; the plan's
        `shared_geometries` counts the reuses (an orthographic plate under a
        directional light is one evaluation). A directional light with an
        `angular_diameter_deg` is integrated like the `extended` light of
        /v1/brdf (exact rule, uniform weighting) over ψ ± δ/2 and the
        azimuths Φ ± asin(sin(δ/2)/sin ψ) the disc subtends; a point light is
        collimated at each point, with the inverse-square law. An `ambient`
        sky of uniform radiance L_a adds, at each sample that sees the
        surface, XYZ = π L_a Σ_λ w_λ ρ(λ) with the sky illuminant's weights:
        ρ = R_s(θ) + ∫ f cos ψ dω over the hemisphere, the directional
        albedo towards the view plus the varnish's mirror of the sky (a sky
        of radiance 1/π, irradiance 1, gives a white Lambertian surface
        Y = 100). ρ depends on the view's angle θ from the normal and, for
        brushed metal, on the strokes' azimuth relative to the view's; the
        render tabulates it once (the plan's `ambient`) and interpolates,
        within the `tolerance` relative to the table's largest value; with
        an `artwork`, one table per overprint of its mapped inks, mixed at
        each sample by the Demichel areas of its coverages (ρ is linear in
        them). Otherwise the metal is rendered without an environment: no
        shadows (one convex object), no interreflections.

        **Answers.** PNG by default (`image/png`, or `?format=png`): RGBA,
        alpha the fraction of the pixel's samples that met the object
        (straight, not premultiplied), colour adapted (Bradford) from the
        first light's illuminant white to D65 and written in sRGB (tagged
        with the `sRGB` chunk) or Display P3 (the `cICP` chunk, with `cHRM`
        and `gAMA`), after `exposure` (stops) and the tone map: `clip` cuts
        each channel at 1 (colorimetric where in range: the default for
        proofing); `hue-preserving` scales a pixel whose largest linear
        channel c exceeds 0.8 as a whole by g(c)/c, g(c) = 0.8 + 0.2(1 −
        e^{−(c − 0.8)/0.2}), so that a gold highlight stays gold. Channels
        below 0 (outside the gamut) are cut at 0. `?format=npy` (or `Accept:
        application/x-npy`): linear XYZ as float32 (H, W, 3) before any
        tone mapping, 0 where nothing is hit, row 0 at the top.
        `?format=npy&aov=geometry`: float32 (H, W, 4) of the first light's
        (ψ, θ, φ, σ) in degrees at each pixel centre (ψ or θ above 90 where
        the light or the camera is below the surface there), −1 where no
        object is hit. The plan travels in the `X-Glint-Plan` header.

        **Limits.** width and height 1–2048, at most 4 Mpx, 1–64 samples
        per pixel, 1–8 lights; the work (samples × lights × wavelengths ×
        the lights' quadrature points, as if nothing were shared) is held to
        the server's work limit (413). Renders are not run as jobs
        (`Prefer: respond-async` is ignored).
      parameters:
        - name: format
          in: query
          required: false
          description: '`png` (the default) or `npy`.'
          schema:
            type: string
            enum: [png, npy]
        - name: aov
          in: query
          required: false
          description: 'With `format=npy`: `geometry`, the per-pixel model geometry instead of XYZ.'
          schema:
            type: string
            enum: [geometry]
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/RenderRequest'
            examples:
              brushed-can:
                summary: A 330 ml can of brushed aluminium (circumferential strokes) under a gold lacquer, one directional light
                value:
                  material:
                    metal: al
                  roughness:
                    m_parallel: 0.05
                    m_perpendicular: 0.25
                    stroke_azimuth_deg: 90
                  varnish:
                    index: 1.5
                    layers:
                      - optical_depth:
                          wavelengths_nm: [380, 450, 520, 600, 780]
                          values: [1.4, 0.9, 0.25, 0.05, 0.02]
                  object:
                    type: cylinder
                    radius: 33
                    height: 115
                    center: [0, 0, 0]
                    axis: [0, 0, 1]
                  camera:
                    projection: perspective
                    position: [0, -300, 60]
                    look_at: [0, 0, 0]
                    up: [0, 0, 1]
                    fov_deg: 30
                    width: 96
                    height: 96
                  lights:
                    - type: directional
                      direction: [-1, -1, 1]
                      irradiance: 1
                      illuminant: D50
                  output:
                    tone_map: hue-preserving
              plate-under-a-lamp:
                summary: An orthographic plate of brushed steel under a directional light of 5° angular size, Display P3, 16 bits
                value:
                  material:
                    metal: fe
                  roughness:
                    m_parallel: 0.03
                    m_perpendicular: 0.1
                    stroke_azimuth_deg: 0
                  varnish:
                    index: 1.5
                  object:
                    type: plate
                    width: 100
                    height: 100
                    center: [0, 0, 0]
                    normal: [0, 0, 1]
                    tangent: [1, 0, 0]
                  camera:
                    projection: orthographic
                    position: [0, -100, 100]
                    look_at: [0, 0, 0]
                    up: [0, 0, 1]
                    ortho_height: 150
                    width: 64
                    height: 48
                    samples_per_pixel: 4
                  lights:
                    - type: directional
                      direction: [0, 1, 1]
                      irradiance: 1
                      angular_diameter_deg: 5
                      illuminant: D65
                  output:
                    color_space: display-p3
                    bit_depth: 16
              sphere-under-a-sky:
                summary: A varnished gold sphere under one lamp and a uniform sky of a fifth of its irradiance (radiance 0.2/π)
                value:
                  material:
                    metal: au
                  roughness:
                    m: 0.1
                  varnish:
                    index: 1.5
                  object:
                    type: sphere
                    radius: 50
                    center: [0, 0, 0]
                  camera:
                    projection: perspective
                    position: [0, -300, 100]
                    look_at: [0, 0, 0]
                    up: [0, 0, 1]
                    fov_deg: 25
                    width: 48
                    height: 48
                  lights:
                    - type: directional
                      direction: [1, -1, 1]
                      irradiance: 1
                      illuminant: D50
                  ambient:
                    radiance: 0.0637
                    illuminant: D65
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: The picture (PNG), or linear XYZ or the geometry (`.npy`).
          headers:
            X-Glint-Plan:
              description: The plan as JSON (RenderPlan).
              schema:
                type: string
          content:
            image/png:
              schema:
                type: string
                format: binary
            application/x-npy:
              schema:
                type: string
                format: binary
        '400':
          $ref: '#/components/responses/InvalidJson'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '408':
          $ref: '#/components/responses/BodyTimeout'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

  /v1/fit:
    post:
      tags: [fit]
      operationId: fit
      summary: Fit the scene's free parameters to what a (multi-angle) instrument measured.
      description: |
        Measurements in, the scene that reproduces them out. `free` names the
        parameters to fit; everything else is the request's `scene`, which also
        gives the starting values. Each measurement is predicted exactly as
        /v1/color would (the same illuminant, observer, method and wavelength
        grid) and the fit minimises, by Levenberg–Marquardt (MINPACK's
        algorithm, the `levenberg-marquardt` crate) within bounds, the sum
        over measurements of weight × ΔE₀₀² (`objective: de2000`, for `lab`
        or `xyz` measurements; CIEDE2000 with k_L = k_C = k_H = 1) or of
        weight × the mean squared radiance-factor difference
        (`spectral_rms`, for spectra). Three deterministic starts are tried
        (the scene's values first) and, with a slope free, a fourth, the best
        of a 12-point scan of the slopes in log m; with `metal` free, for every
        candidate metal; the best is kept.

        **Geometry.** A measurement at incidence ψ and aspecular angle γ (in
        the plane of incidence, from the mirror direction towards the light,
        as a multi-angle instrument names it: `45as15`) is seen at
        θ = |ψ − γ|, φ = 0 (ψ ≥ γ) or 180°. Its `azimuth_deg` α is the
        azimuth of the instrument's plane of incidence on the sample, from
        the same reference as `roughness.stroke_azimuth_deg`: the strokes
        then lie at σ − α in the instrument's frame. Measuring a brushed
        sample along and across its strokes (α = 0° and 90°) is what tells
        m∥, m⊥ and σ apart.

        **Answers.** The fitted `scene`, ready to post to /v1/color,
        /v1/multiangle or /v1/render; each parameter's `value` and
        `uncertainty` (one standard uncertainty, from the Jacobian at the
        optimum: √diag(s²(JᵀJ)⁻¹) with s² = Σr²/(m − p); `null` at a bound,
        where the data do not determine it, or with as many parameters as
        measured values); the residual per measurement; the predicted
        multi-angle values at 45° incidence for γ = −15°, 5°, 10°, 15°, 25°,
        45°, 75° and 110° (5° and 10° are the near-specular angles an
        instrument cannot measure) with the flop index; and how the fit
        ended (`converged`, `termination`, `iterations`, `evaluations`).

        **Bodies.** JSON (`application/json`), whose `measurements` is a
        list, `{"cgats": "<text>"}` or `{"cxf": "<document>"}`; or the
        document itself, `application/x-cgats` (CGATS.17) or
        `application/xml` / `text/xml` (CxF3), with the rest of the request
        as URL-encoded JSON in `?request=` (without it: the metal and m are
        free, among every database metal). A CGATS file is read in either
        layout a multi-angle instrument exports: one data set per angle
        (the geometry in `ASPECULAR_DEG` with `INCIDENCE_DEG`, in a
        `GEOMETRY`/`ANGLE` field or in the sample name as `45as15`,
        `45as-15`), or one per sample with a column group per angle
        (`LAB_L_45AS15`, …); colour as `LAB_*`, `XYZ_*` or `SPECTRAL_NM_*`
        (percent unless `SPECTRAL_NORM` says otherwise). The file's
        `ILLUMINATION_NAME` and `OBSERVER_ANGLE` are used unless the request
        gives `illuminant` and `observer`. /v1/multiangle's own CGATS answer
        reads back.

        **Limits and refusals.** At most 500 measurements; `max_evaluations`
        (default 20 000, 100–200 000) bounds the evaluations of the scene,
        and their estimated work is held to the server's work limit (413).
        Data that cannot determine the parameters is a 422: every
        measurement at one geometry (field `measurements`), or more free
        parameters than measured values (3 per Lab or XYZ measurement, one
        per wavelength of a spectrum; field `free`). So are combinations the
        scene cannot take (field `free`): `m` with brushed roughness,
        `stroke_azimuth_deg` without it, `metal` with `nk_scale`,
        `varnish_index` on a dispersive varnish, `layer_optical_depth`
        without a varnish.
      parameters:
        - name: request
          in: query
          required: false
          description: With a CGATS or CxF3 body, the rest of the request (FitRequest without `measurements`) as URL-encoded JSON.
          schema:
            type: string
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/FitRequest'
            examples:
              roughness-of-a-gold-lacquer:
                summary: The roughness of varnished gold from six multi-angle L*a*b* measurements
                value:
                  scene:
                    material:
                      metal: au
                    roughness:
                      m: 0.3
                    varnish:
                      index: 1.5
                  free: [m]
                  illuminant: D50
                  observer: CIE1931_2
                  measurements:
                    - {aspecular_deg: -15, lab: [185.42, 18.01, 81.95]}
                    - {aspecular_deg: 15, lab: [171.26, 17.02, 77.15]}
                    - {aspecular_deg: 25, lab: [127.15, 13.06, 59.12]}
                    - {aspecular_deg: 45, lab: [34.91, 4.66, 21.08]}
                    - {aspecular_deg: 75, lab: [0.01, 0.0, 0.01]}
                    - {aspecular_deg: 110, lab: [0.0, 0.0, 0.0]}
              which-metal:
                summary: The metal among four candidates, and its roughness
                value:
                  scene:
                    material:
                      metal: al
                    roughness:
                      m: 0.2
                  free: [metal, m]
                  metals: [ag, al, au, cu]
                  measurements:
                    - {aspecular_deg: -15, lab: [166.14, 14.07, 52.9]}
                    - {aspecular_deg: 15, lab: [135.49, 12.26, 45.89]}
                    - {aspecular_deg: 25, lab: [121.99, 11.22, 42.03]}
                    - {aspecular_deg: 45, lab: [88.26, 8.51, 31.91]}
                    - {aspecular_deg: 75, lab: [27.06, 3.52, 13.2]}
                  illuminant: D65
                  observer: CIE1964_10
          application/x-cgats:
            schema:
              type: string
              description: A multi-angle CGATS.17 export (see above).
          application/xml:
            schema:
              type: string
              description: A CxF3 document with MultiAngle geometry.
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: The fitted scene, its parameters with uncertainties, the residuals and the predicted multi-angle values.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/FitResponse'
        '400':
          $ref: '#/components/responses/InvalidJson'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '408':
          $ref: '#/components/responses/BodyTimeout'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

  /v1/difference:
    post:
      tags: [color]
      operationId: computeDifference
      summary: Colour differences CIEDE2000 and CIE 1976 ΔE*ab of CIELAB pairs.
      description: |
        For every pair, ΔE₀₀ (CIEDE2000, CIE 142:2001, with the parametric
        factors k_L = k_C = k_H = 1) and ΔE*ab (CIE 1976, the Euclidean
        distance in L*a*b*), in the order of `pairs`. Both depend only on the
        L*a*b* values, not on the white they are relative to. L* is not
        limited to [0, 100] (the L* > 100 of metal highlights are accepted).

        Between 1 and 100 000 pairs; the 4 MiB body limit (413) may bind
        first. The response is always JSON (`format` and `Accept` are
        ignored).
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/DifferenceRequest'
            examples:
              sharma-pairs:
                summary: Two pairs of Sharma, Wu & Dalal (2005), Table 1 (pairs 1 and 25; ΔE₀₀ = 2.0425 and 1.2644)
                value:
                  pairs:
                    - lab1: [50.0, 2.6772, -79.7751]
                      lab2: [50.0, 0.0, -82.7485]
                    - lab1: [60.2574, -34.0099, 36.2677]
                      lab2: [60.4626, -34.1751, 39.4387]
              highlight-against-flop:
                summary: A metallic highlight (L* > 100) against its flop colour
                value:
                  pairs:
                    - lab1: [109.09, -0.48, -0.93]
                      lab2: [18.69, -0.13, -0.25]
      responses:
        '401':
          $ref: '#/components/responses/Unauthorized'
        '200':
          description: One difference per pair, in request order.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DifferenceResponse'
              example:
                results:
                  - de2000: 2.0424596801565738
                    de76: 4.001063283678486
                  - de2000: 1.2644200135991919
                    de76: 3.1819238017275016
        '400':
          $ref: '#/components/responses/InvalidJson'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '408':
          $ref: '#/components/responses/BodyTimeout'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/DifferenceUnprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

components:
  responses:
    InvalidJson:
      description: '`invalid_json`: the body is not valid JSON (the message gives the parser''s position). `invalid_body`: the body could not be read (it ended before its declared length, or its chunked encoding is malformed).'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: invalid_json
              message: 'the body is not valid JSON: EOF while parsing an object at line 1 column 1'
    Unprocessable:
      description: |
        The body is JSON but not a valid request. `error.code` is one of
        `invalid_parameter` (a field is missing, unknown, of the wrong type or
        out of range; also a body that is not an object, with `field` = ""),
        `unknown_metal` (`material.metal` names no metal of the database; the
        message lists the known ids) or `wavelength_out_of_range` (a requested
        wavelength lies outside the metal's table; the message names the
        table's range; `field` = `wavelengths_nm`).
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          examples:
            invalid_parameter:
              value:
                error:
                  code: invalid_parameter
                  message: 'roughness.m = 0 is out of range: m must be > 0: between 1e-6 and 100 (typical 0.01–0.5)'
                  field: roughness.m
            unknown_metal:
              value:
                error:
                  code: unknown_metal
                  message: 'unknown metal ''zz''; known ids: fe, al, cr, … (GET /v1/metals lists them), or send your own table as {"nk": ...}'
                  field: material.metal
            wavelength_out_of_range:
              value:
                error:
                  code: wavelength_out_of_range
                  message: wavelength 100 nm is outside the table of 'fe', which covers 188–1937 nm; tables are not extrapolated
                  field: wavelengths_nm
    UnknownMetal:
      description: '`unknown_metal`: no metal has this id (the message lists the known ids).'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: unknown_metal
              message: 'unknown metal ''zz''; known ids: fe, al, cr, cu, au, ag, …'
    RequestTooLarge:
      description: |
        `request_too_large`: the body exceeds 4 194 304 bytes, or the request
        asks for more than 1 000 000 geometries, 4 001 wavelengths, 4 000 000
        values or the evaluations the server computes within its time limit
        (see POST /v1/brdf). Refused before any work — a declared
        `Content-Length` over the limit before the body is sent, so
        `Expect: 100-continue` gets this answer instead of `100 Continue`;
        split the request.
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: request_too_large
              message: geometry has 8100000 points; at most 1000000 are allowed per request — split the scan
    MethodNotAllowed:
      description: '`method_not_allowed`: the route exists but not for this HTTP method.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: method_not_allowed
              message: DELETE is not allowed on /v1/brdf
    NotFound:
      description: '`not_found`: no route for this path (answered for any path not listed in this document).'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: not_found
              message: no route for GET /v2/brdf; see /openapi.yaml for the routes
    JobAccepted:
      description: 'Accepted as a job (`Prefer: respond-async`): `Location` is its URL; `Preference-Applied: respond-async`.'
      headers:
        Location:
          schema:
            type: string
          description: The job's URL, /v1/jobs/{id}.
      content:
        application/json:
          schema:
            type: object
            required: [id, state, href]
            properties:
              id:
                type: string
                pattern: '^[0-9a-f]{32}$'
              state:
                type: string
                const: running
              href:
                type: string
          example:
            id: 3f9a0c4b1d2e5f60718293a4b5c6d7e8
            state: running
            href: /v1/jobs/3f9a0c4b1d2e5f60718293a4b5c6d7e8
    Unauthorized:
      description: '`unauthorized`: the server was started with API keys (`--api-key-file`) and the request has no `Authorization: Bearer <key>` with one of them. Only `/v1/*` needs a key.'
      headers:
        WWW-Authenticate:
          schema:
            type: string
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: unauthorized
              message: 'this server requires an API key: send `Authorization: Bearer <key>`'
    UnknownJob:
      description: '`unknown_job`: no such job on this replica (never made, deleted, or expired).'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: unknown_job
              message: no job 3f9a0c4b1d2e5f60718293a4b5c6d7e8 on this replica
    BodyTimeout:
      description: '`body_timeout`: the body did not all arrive within 30 s.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: body_timeout
              message: the request body did not arrive within 30 s; send the whole body at once
    Overloaded:
      description: '`shutting_down`: the server is stopping and its shutdown grace ended before this computation did; retry (another replica answers). `overloaded`: every compute slot was held by other requests for the whole 60 s time limit, or the server has too many open connections; retry later. `compute_timeout`: the computation itself ran past the 60 s time limit and was cancelled; ask for less (fewer geometries or wavelengths, a looser tolerance, a narrower source). Both are the server''s capacity, not a defect; what is refused before any work is 413 `request_too_large`.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: overloaded
              message: the server is busy with other computations and none finished within 60 s; retry later
    Internal:
      description: '`internal`: never expected (a bug); the detail is logged by the service, not returned.'
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: internal
              message: internal error; it has been logged

    ColorUnprocessable:
      description: |
        The body (or the `format` query parameter) is not a valid colour
        request. `error.code` is one of:
        * `invalid_parameter` — a field is missing, unknown, of the wrong
          type or out of range (also a body that is not an object, with
          `field` = ""). In particular: `format` other than `json`,
          `cgats` or `cxf` (field `format`); for `format=cxf`, a colour grid
          CxF3 cannot hold — not a whole start within 360–400 nm with an
          even step of 1, 2, 5, 10 or 20 nm (field `wavelengths_nm`); an unknown `illuminant` or `observer`
          name; a custom SPD that is malformed, has a negative value, does
          not cover the colour range (all of 380–780 nm for `astm-e308`) or
          has no power where ȳ > 0 (field `illuminant`…); a colour grid with
          a wavelength outside 380–780 nm (the CIE tables' range; this is
          `invalid_parameter`, not `wavelength_out_of_range`), with fewer
          than two wavelengths or not strictly ascending, or, for
          `astm-e308`, not a regular 10 or 20 nm grid starting at
          380 + k·step (field `wavelengths_nm`);
        * `unknown_metal` — `material.metal` names no metal of the database
          (the message lists the known ids);
        * `wavelength_out_of_range` — a wavelength of the colour grid lies
          outside the material's n, κ table (the message names the table's
          range; `field` = `wavelengths_nm`).
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          examples:
            unknown_format:
              value:
                error:
                  code: invalid_parameter
                  message: "unknown format 'xml'; allowed: json, cgats, cxf"
                  field: format
            outside_cie_tables:
              value:
                error:
                  code: invalid_parameter
                  message: colour wavelengths must lie within 380–780 nm, where the CIE 1 nm tables are defined (got 360 nm)
                  field: wavelengths_nm
            astm_e308_grid:
              value:
                error:
                  code: invalid_parameter
                  message: astm-e308 needs wavelengths on a regular 10 or 20 nm grid starting at a multiple of the interval (e.g. 380, 390, …, 780); got 81 samples from 380 to 780 nm
                  field: wavelengths_nm
            illuminant_range:
              value:
                error:
                  code: invalid_parameter
                  message: the illuminant SPD covers 400–700 nm but the colour range is 380–780 nm; it must cover the whole range
                  field: illuminant
            unknown_metal:
              value:
                error:
                  code: unknown_metal
                  message: 'unknown metal ''zz''; known ids: fe, al, cr, … (GET /v1/metals lists them), or send your own table as {"nk": ...}'
                  field: material.metal
            wavelength_out_of_range:
              value:
                error:
                  code: wavelength_out_of_range
                  message: wavelength 380 nm is outside the table of 'custom', which covers 400–700 nm; tables are not extrapolated
                  field: wavelengths_nm
    DifferenceUnprocessable:
      description: |
        `invalid_parameter`: `pairs` is missing, not a list, empty or longer
        than 100 000; a pair has a member other than `lab1`, `lab2`; or a
        colour is not exactly three numbers in [−1000, 1000] (`field` names
        it, e.g. `pairs[3].lab2`).
      content:
        application/json:
          schema:
            $ref: '#/components/schemas/Error'
          example:
            error:
              code: invalid_parameter
              message: 'pairs[0].lab1 must have exactly three numbers [L*, a*, b*]'
              field: pairs[0].lab1

  parameters:
    PreferAsync:
      name: Prefer
      in: header
      required: false
      description: '`respond-async` (RFC 7240) runs the request as a job: a 202 with the job''s URL instead of the answer (see GET /v1/jobs/{id}). Other preferences are ignored.'
      schema:
        type: string
        examples: [respond-async]
    JobId:
      name: id
      in: path
      required: true
      description: The job's id, as in the `Location` of its 202.
      schema:
        type: string
        pattern: '^[0-9a-f]{32}$'
    BrdfFormat:
      name: format
      in: query
      required: false
      description: |
        Response format of /v1/brdf: `json` (default) or `npy`. When present
        it wins over the `Accept` header, which otherwise decides by q-value
        (`application/x-npy` preferred to `application/json` selects npy;
        ties and headers that accept neither give JSON).
        Any other value is 422 `invalid_parameter` with `field` = `format`.
      schema:
        type: string
        enum: [json, npy]
      example: npy
    Format:
      name: format
      in: query
      required: false
      description: |
        Response format: `json` (`application/json`), `cgats` (CGATS.17
        text, `application/x-cgats; charset=utf-8`) or `cxf` (a CxF3
        document, `application/xml; charset=utf-8`). When present it wins
        over the `Accept` header; when absent, the `Accept` header decides by
        q-value between `application/json`, `application/x-cgats` and
        `application/xml` (ties and anything else: JSON). Any other value is
        422 `invalid_parameter` with `field` = `format`.
      schema:
        type: string
        enum: [json, cgats, cxf]
      example: cgats

  schemas:
    # ------------------------------------------------------------------ errors
    Error:
      type: object
      description: |
        The body of every 4xx/5xx response. Codes and statuses:

        | code | status | meaning |
        |---|---|---|
        | `invalid_json` | 400 | the body is not valid JSON |
        | `invalid_body` | 400 | the body ended before its declared length, or its chunked encoding is malformed |
        | `body_timeout` | 408 | the body did not all arrive within the time limit |
        | `invalid_parameter` | 422 | a field is missing, unknown, of the wrong type or out of range |
        | `unknown_metal` | 404 on GET /v1/metals/{id}; 422 inside a request body | no metal has this id |
        | `wavelength_out_of_range` | 422 | a requested wavelength lies outside the metal's table (the message names its range) |
        | `request_too_large` | 413 | body, geometries, wavelengths, values or work exceed the limits (refused before any work) |
        | `compute_timeout` | 503 | the computation ran past the time limit and was cancelled |
        | `not_found` | 404 | no such route |
        | `method_not_allowed` | 405 | the route does not accept this method |
        | `overloaded` | 503 | no compute slot was free within the time limit, or too many connections are open |
        | `unauthorized` | 401 | API keys are required (`--api-key-file`) and none of them was sent |
        | `unknown_job` | 404 | no such job on this replica |
        | `job_running` | 409 | the job has not finished yet |
        | `shutting_down` | 503 | the server is stopping and cancelled the computation at the end of its grace |
        | `internal` | 500 | an unexpected failure (logged) |
      required: [error]
      additionalProperties: false
      properties:
        error:
          type: object
          required: [code, message]
          additionalProperties: false
          properties:
            code:
              type: string
              description: Stable machine code (see the table above).
              enum:
                - invalid_json
                - invalid_body
                - body_timeout
                - invalid_parameter
                - unknown_metal
                - wavelength_out_of_range
                - request_too_large
                - not_found
                - method_not_allowed
                - overloaded
                - compute_timeout
                - shutting_down
                - unauthorized
                - unknown_job
                - job_running
                - internal
            message:
              type: string
              description: What is wrong and how to fix it, for humans.
            field:
              type: string
              description: |
                JSON path of the field at fault, when one field is at fault:
                members joined by `.`, array elements as `[i]`, e.g.
                `material.nk.n[2]`, `geometry[3].incidence_deg`,
                `varnish.index.cauchy.b_um2`. The empty string means the body
                itself (e.g. a body that is not a JSON object). Absent when no
                single field is at fault.

    # ------------------------------------------------------------- service
    JobStatus:
      type: object
      required: [id, route, state, progress, elapsed_s]
      properties:
        id:
          type: string
          pattern: '^[0-9a-f]{32}$'
        route:
          type: string
          enum: [/v1/brdf, /v1/color, /v1/multiangle]
        state:
          type: string
          enum: [running, succeeded, failed]
        progress:
          type: number
          minimum: 0
          maximum: 1
          description: Fraction of the geometries evaluated (1 once finished).
        elapsed_s:
          type: number
          minimum: 0
        eta_s:
          type: number
          minimum: 0
          description: Seconds left, from the progress so far (absent until there is some, and once finished).
        result:
          type: string
          description: The URL of the answer, once succeeded.
        error:
          type: object
          description: Why it failed (as `Error.error`).

    Readiness:
      type: object
      required: [status]
      properties:
        status:
          type: string
          enum: [ready, not_ready]

    Health:
      type: object
      required: [status]
      properties:
        status:
          type: string
          const: ok
          description: Always `ok`.

    # -------------------------------------------------------------- metals
    MetalSummary:
      type: object
      description: One metal of the database, without its table.
      required: [id, name, wavelength_range_nm, source, reference, licence, notes]
      properties:
        id:
          type: string
          pattern: '^[a-z0-9_-]+$'
          description: 'Database id, used as `{"material": {"metal": "<id>"}}`, e.g. `fe`, `al`, `fe-querry`.'
          examples: [fe]
        name:
          type: string
          description: Display name, e.g. `Iron`. Several ids may share a name (alternative datasets of one metal).
          examples: [Iron]
        wavelength_range_nm:
          type: array
          description: '[first, last] tabulated vacuum wavelength, nm: the range in which the table can be used (no extrapolation).'
          items:
            type: number
          minItems: 2
          maxItems: 2
          examples: [[188.0, 1937.0]]
        source:
          type: string
          description: The dataset the numbers come from (the `dataset` column of the database index).
        reference:
          type: string
          description: Bibliographic reference of the dataset.
        licence:
          type: string
          description: Licence of the data.
        notes:
          type: string
          description: Caveats about the dataset (sample, precision, how it compares to alternatives).
    MetalDetail:
      description: One metal with its table, exactly as the service interpolates it.
      allOf:
        - $ref: '#/components/schemas/MetalSummary'
        - type: object
          required: [interpolation, wavelengths_nm, n, k]
          properties:
            interpolation:
              type: string
              const: linear in wavelength; no extrapolation
              description: How the table is used between (and outside) its rows.
            wavelengths_nm:
              type: array
              description: Strictly ascending vacuum wavelengths, nm.
              items:
                type: number
                exclusiveMinimum: 0
              minItems: 2
            n:
              type: array
              description: Real part n(λ) > 0 of the complex index, one per wavelength.
              items:
                type: number
                exclusiveMinimum: 0
            k:
              type: array
              description: Extinction coefficient κ(λ) ≥ 0, one per wavelength.
              items:
                type: number
                minimum: 0
    MetalList:
      type: object
      required: [metals]
      properties:
        metals:
          type: array
          description: Every metal, in the order of the database index.
          items:
            $ref: '#/components/schemas/MetalSummary'

    # -------------------------------------------------------- scene pieces
    Material:
      description: |
        The metal's complex refractive index n + iκ: exactly one of a database
        metal, one constant index, or a custom table (mixing the forms is
        refused with 422 `invalid_parameter`, field `material`).
      oneOf:
        - $ref: '#/components/schemas/MetalMaterial'
        - $ref: '#/components/schemas/ConstantMaterial'
        - $ref: '#/components/schemas/NkTableMaterial'
    MetalMaterial:
      type: object
      title: Database metal
      description: |
        A table of the database (GET /v1/metals), interpolated linearly in
        wavelength. An unknown id is 422 `unknown_metal`; a requested
        wavelength outside the table's `wavelength_range_nm` is 422
        `wavelength_out_of_range`.
      required: [metal]
      additionalProperties: false
      properties:
        metal:
          type: string
          description: Database id, e.g. `fe`, `al`, `cu`, `au`, `ag`, `cr`, `ni`, `ti`, `brass`, `stainless`, `fe-querry`.
          examples: [fe]
        n: {$ref: '#/components/schemas/Absent'}
        k: {$ref: '#/components/schemas/Absent'}
        nk: {$ref: '#/components/schemas/Absent'}
    ConstantMaterial:
      type: object
      title: Constant index
      description: One index n + iκ used at every wavelength (no wavelength limit beyond the global one). Both members are required.
      required: [n, k]
      additionalProperties: false
      properties:
        n:
          type: number
          description: Real part n of the index.
          exclusiveMinimum: 0
          maximum: 1000
          examples: [2.29]
        k:
          type: number
          description: Extinction coefficient κ (imaginary part of the index).
          minimum: 0
          maximum: 1000
          examples: [3.37]
        metal: {$ref: '#/components/schemas/Absent'}
        nk: {$ref: '#/components/schemas/Absent'}
    NkTableMaterial:
      type: object
      title: Custom table
      description: A table sent with the request, used like a database table (linear interpolation, no extrapolation).
      required: [nk]
      additionalProperties: false
      properties:
        nk:
          $ref: '#/components/schemas/NkTable'
        metal: {$ref: '#/components/schemas/Absent'}
        n: {$ref: '#/components/schemas/Absent'}
        k: {$ref: '#/components/schemas/Absent'}
    NkTable:
      type: object
      description: |
        Columns of equal length, at least 2 rows. Every requested wavelength
        must lie within [first, last] of `wavelengths_nm`, else 422
        `wavelength_out_of_range`. A faulty row is reported with its index,
        e.g. field `material.nk.n[2]`.
      required: [wavelengths_nm, n, k]
      additionalProperties: false
      properties:
        wavelengths_nm:
          type: array
          description: Strictly ascending vacuum wavelengths, nm, each finite and > 0.
          minItems: 2
          items:
            type: number
            exclusiveMinimum: 0
        n:
          type: array
          description: n at each wavelength, 0 < n ≤ 1000.
          minItems: 2
          items:
            type: number
            exclusiveMinimum: 0
            maximum: 1000
        k:
          type: array
          description: κ at each wavelength, 0 ≤ κ ≤ 1000.
          minItems: 2
          items:
            type: number
            minimum: 0
            maximum: 1000

    Roughness:
      description: |
        The r.m.s. facet slope of the Beckmann distribution: isotropic, or
        anisotropic for brushed metal (Eq. 19; docs/model.md §Ingredients).
        Exactly one form: `m` together with any anisotropic member is refused.
      oneOf:
        - $ref: '#/components/schemas/IsotropicRoughness'
        - $ref: '#/components/schemas/AnisotropicRoughness'
    IsotropicRoughness:
      type: object
      title: Isotropic
      required: [m]
      additionalProperties: false
      properties:
        m:
          $ref: '#/components/schemas/Slope'
        m_parallel: {$ref: '#/components/schemas/Absent'}
        m_perpendicular: {$ref: '#/components/schemas/Absent'}
        stroke_azimuth_deg: {$ref: '#/components/schemas/Absent'}
    AnisotropicRoughness:
      type: object
      title: Anisotropic (brushed)
      description: m(β) = m∥ m⊥ / sqrt(m⊥² cos²β + m∥² sin²β), β being the facet-tilt azimuth relative to the strokes. Both slopes are required.
      required: [m_parallel, m_perpendicular]
      additionalProperties: false
      properties:
        m_parallel:
          allOf:
            - $ref: '#/components/schemas/Slope'
          description: r.m.s. slope m∥ along the strokes.
          examples: [0.02]
        m_perpendicular:
          allOf:
            - $ref: '#/components/schemas/Slope'
          description: r.m.s. slope m⊥ across the strokes.
          examples: [0.08]
        stroke_azimuth_deg:
          type: [number, 'null']
          description: Azimuth σ of the strokes, degrees, measured from +x towards +y (0 = strokes in the plane of incidence).
          default: 0
          minimum: -360
          maximum: 360
        m: {$ref: '#/components/schemas/Absent'}
    Absent:
      type: 'null'
      description: A member of another form of the object, given as `null`, which counts as absent.
    Slope:
      type: number
      description: r.m.s. facet slope m (> 0; typical 0.01–0.5). The lobe is about 2·m radians wide.
      minimum: 0.000001
      maximum: 100
      examples: [0.03]

    Varnish:
      type: [object, 'null']
      description: |
        A perfectly plane, clear varnish over the metal; `null` or absent
        means bare metal. Light refracts into it (Snell), the metal sees the
        index (n + iκ)/n_v, and the air↔varnish transmittances weight the
        lobe. The varnish's own mirror reflection (weight R_s) is not part
        of the BRDF; it is reported as `varnish_specular`.
      default: null
      required: [index]
      additionalProperties: false
      properties:
        index:
          $ref: '#/components/schemas/VarnishIndex'
        layers:
          $ref: '#/components/schemas/Layers'
    Layers:
      type: [array, 'null']
      description: |
        Absorbing layers under the varnish's surface — a tinted lacquer, a
        transparent ink — each plane, homogeneous and non-scattering, of the
        varnish's index, between it and the metal. The BRDF (both model
        variants, every light source, each ray of an extended or point
        source) is multiplied by A(λ) = exp(−τ(λ) (1/cos ψ_v + 1/cos θ_v)),
        ψ_v and θ_v being the refracted incidence and observation of the mean
        surface (the air angles when n_v = 1; A → 0 at grazing) and τ the
        layers' optical depths added. The varnish's own mirror reflection
        (`varnish_specular`) is unchanged; light the layer reflects back down
        is neglected, as it is for the clear varnish. τ = 0 is the clear
        varnish to the bit. The plan reports the layers and the range of
        their summed optical depth. Glint ships no lacquer or ink data: no
        open absorption data exists for them; measure them, or fit them.
      default: null
      maxItems: 16
      items:
        $ref: '#/components/schemas/Layer'
    Layer:
      description: One absorbing layer, given by exactly one of its optical depth, its absorption coefficient and thickness, or its one-pass normal internal transmittance.
      oneOf:
        - type: object
          title: Optical depth
          required: [optical_depth]
          additionalProperties: false
          properties:
            optical_depth:
              description: τ(λ) = α(λ)·d, dimensionless.
              allOf:
                - $ref: '#/components/schemas/OpticalDepth'
        - type: object
          title: Absorption coefficient and thickness
          required: [alpha_per_um, thickness_um]
          additionalProperties: false
          properties:
            alpha_per_um:
              description: α(λ) in 1/µm, between 0 and 1000; τ = α·d.
              oneOf:
                - type: number
                  minimum: 0
                  maximum: 1000
                  examples: [0.05]
                - $ref: '#/components/schemas/SpectrumTable'
            thickness_um:
              type: number
              description: d in µm.
              minimum: 0
              maximum: 1000
              examples: [4]
        - type: object
          title: Internal transmittance
          required: [internal_transmittance]
          additionalProperties: false
          properties:
            internal_transmittance:
              description: T(λ) = e^−τ of one pass at normal incidence, in (0, 1] (an opaque layer has none; use `optical_depth`). τ = −ln T is taken at the table's points, which are then interpolated.
              oneOf:
                - type: number
                  exclusiveMinimum: 0
                  maximum: 1
                  examples: [0.8]
                - $ref: '#/components/schemas/SpectrumTable'
    OpticalDepth:
      description: An optical depth τ between 0 and 1000, the same at every wavelength, or a table.
      oneOf:
        - type: number
          minimum: 0
          maximum: 1000
          examples: [0.3]
        - $ref: '#/components/schemas/SpectrumTable'
    SpectrumTable:
      type: object
      title: Table
      description: |
        Values at strictly ascending wavelengths (at least two points),
        interpolated linearly like the metal tables and never extrapolated:
        a requested (or colour-grid) wavelength outside the table is 422
        `wavelength_out_of_range` on the field of the table. The values must
        lie in the field's range.
      required: [wavelengths_nm, values]
      additionalProperties: false
      properties:
        wavelengths_nm:
          type: array
          minItems: 2
          items:
            type: number
            exclusiveMinimum: 0
          examples: [[380, 480, 580, 780]]
        values:
          type: array
          minItems: 2
          items:
            type: number
          examples: [[1.2, 0.6, 0.1, 0.05]]
    Print:
      type: [object, 'null']
      description: |
        Halftone inks printed on the metal, under the varnish, in the order
        listed (first printed first: an opaque ink hides what was printed
        before it). k inks of coverages c_i printed as independent screens
        leave each of the 2^k overprints S (a set of inks) on the fraction
        a_S = Π_{i∈S} c_i Π_{i∉S} (1 − c_i) (Demichel), and the area's BRDF is
        Σ_S a_S f_S: f_S is the metal's BRDF under the optical depths of S's
        transparent inks (plus the layers'), or, where S holds an opaque ink,
        the topmost one's Lambertian BRDF with Saunderson's correction,
        (1 − R_s(ψ))(1 − R_s(θ)) ρ / (π n_v² (1 − ρ r_i)) (ρ/π without a
        varnish; r_i the varnish's internal diffuse reflectance, 0.596 for
        n_v = 1.5), attenuated by the transparent inks printed after it and
        by the layers. This is a spectral Neugebauer model whose primaries
        come from the physics, without optical dot gain. The plan lists the
        overprints of non-zero area with their areas; the sum is evaluated
        ink by ink, in k steps, which gives it exactly.
      default: null
      required: [inks]
      additionalProperties: false
      properties:
        inks:
          type: array
          maxItems: 8
          description: At most 8 inks (256 overprints), of unique names.
          items:
            $ref: '#/components/schemas/Ink'
    Ink:
      description: A transparent ink (an optical depth) or an opaque one (an albedo), with its coverage.
      oneOf:
        - type: object
          title: Transparent ink
          required: [name, optical_depth, coverage]
          additionalProperties: false
          properties:
            name:
              $ref: '#/components/schemas/InkName'
            optical_depth:
              $ref: '#/components/schemas/OpticalDepth'
            coverage:
              $ref: '#/components/schemas/Coverage'
        - type: object
          title: Opaque ink
          required: [name, albedo, coverage]
          additionalProperties: false
          properties:
            name:
              $ref: '#/components/schemas/InkName'
            albedo:
              description: The Lambertian albedo ρ(λ) between 0 and 1 (an opaque white base coat ≈ 0.85).
              oneOf:
                - type: number
                  minimum: 0
                  maximum: 1
                  examples: [0.85]
                - $ref: '#/components/schemas/SpectrumTable'
            coverage:
              $ref: '#/components/schemas/Coverage'
    InkName:
      type: string
      description: The ink's name, unique within the print; the plan's overprints name their inks by it.
      minLength: 1
      maxLength: 64
      examples: [yellow]
    Coverage:
      type: number
      description: The fraction c of the area the ink covers (its halftone's dot area), 0 to 1.
      minimum: 0
      maximum: 1
      examples: [0.4]
    VarnishIndex:
      description: The varnish's refractive index n_v, constant or dispersive (Cauchy). n_v must stay within [1, 3] at every requested wavelength.
      oneOf:
        - type: number
          title: Constant
          description: Constant index n_v (typical 1.5). n_v = 1 reduces to bare metal.
          minimum: 1
          maximum: 3
          examples: [1.5]
        - $ref: '#/components/schemas/CauchyIndex'
    CauchyIndex:
      type: object
      title: Cauchy
      required: [cauchy]
      additionalProperties: false
      properties:
        cauchy:
          type: object
          description: |
            n_v(λ) = a + b/λ² with λ in µm. A combination that exceeds 3 at
            any requested wavelength is refused (422, field
            `varnish.index.cauchy`).
          required: [a, b_um2]
          additionalProperties: false
          properties:
            a:
              type: number
              description: Cauchy's A (the index at long wavelengths).
              minimum: 1
              maximum: 3
              examples: [1.49]
            b_um2:
              type: number
              description: Cauchy's B in µm² (typical 0.003–0.01; 0 means no dispersion).
              minimum: 0
              maximum: 1
              examples: [0.0045]

    Light:
      description: |
        The light source; absent or `null` means collimated. The geometry's
        incidence ψ_c is the direction of the source (its central ray).
      default:
        type: collimated
      oneOf:
        - $ref: '#/components/schemas/CollimatedLight'
        - $ref: '#/components/schemas/ExtendedLight'
        - $ref: '#/components/schemas/PointLight'
        - type: 'null'
          title: Absent
      discriminator:
        propertyName: type
        mapping:
          collimated: '#/components/schemas/CollimatedLight'
          extended: '#/components/schemas/ExtendedLight'
          point: '#/components/schemas/PointLight'
    CollimatedLight:
      type: object
      title: Collimated
      description: 'Parallel light from the geometry''s incidence: the BRDF itself.'
      required: [type]
      additionalProperties: false
      properties:
        type:
          type: string
          enum: [collimated]
          description: Discriminator.
    ExtendedLight:
      type: object
      title: Extended
      description: |
        The paper's extended source (Eq. 27–32): rays arrive from the
        rectangle Ω = [ψ1, ψ2] × [Φ1, Φ2] of incidence and azimuth; the
        geometry's incidence ψ_c is the central ray (Φ = 0) and must lie
        within `incidence_range_deg` (else 422, field
        `geometry[i].incidence_deg`). The result is the weighted mean
        ∫∫ w(ψ) B(ψ, Φ) dψ dΦ / ∫∫ w(ψ) dψ dΦ, integrated over ψ only when the
        azimuth range is degenerate, converged to `tolerance`. An integral is
        skipped (the central ray used) when the spread is negligible against
        the lobe width (see `plan.skip_rule`).
      required: [type, incidence_range_deg]
      additionalProperties: false
      properties:
        type:
          type: string
          enum: [extended]
          description: Discriminator.
        incidence_range_deg:
          type: array
          description: '[ψ1, ψ2], degrees, ordered ψ1 ≤ ψ2, each in [0, 90]; contains every geometry''s incidence.'
          minItems: 2
          maxItems: 2
          items:
            type: number
            minimum: 0
            maximum: 90
          examples: [[14.2, 19.8]]
        azimuth_range_deg:
          type: [array, 'null']
          description: '[Φ1, Φ2], degrees, the azimuth spread of the source around the central ray, with −180 ≤ Φ1 ≤ 0 ≤ Φ2 ≤ 180. [0, 0] (the default) is a 1-D source in the plane of incidence.'
          default: [0, 0]
          minItems: 2
          maxItems: 2
          prefixItems:
            - type: number
              minimum: -180
              maximum: 0
            - type: number
              minimum: 0
              maximum: 180
        weighting:
          type: [string, 'null']
          description: |
            Weight w(ψ) of the rays: `uniform` w = 1 (the paper's "even
            simpler approximation") or `cauchy` w = cos²ψ = 1/(1 + tan²ψ)
            (Eq. 29).
          enum: [uniform, cauchy, null]
          default: uniform
        method:
          type: [string, 'null']
          description: |
            `shift` (Eq. 31, the paper's approximation): the central lobe
            shifted, B = BRDF at ψ_c observed at (θ + ψ_c − ψ, φ − Φ), folded
            through the normal when the shifted θ leaves [0°, 90°] and 0 past
            90°. `exact`: the full BRDF with the true incident direction
            L = (−sin ψ cos Φ, −sin ψ sin Φ, cos ψ), observed at (θ, φ).
          enum: [shift, exact, null]
          default: shift
    PointLight:
      type: object
      title: Point
      description: |
        An isotropic point source at `distance` from the centre of a disc
        sample of radius `sample_radius` (same length unit), at the geometry's
        incidence ψ_c (which must be < 90°) and azimuth 0; the observer is at
        infinity in direction (θ, φ). Each point of the disc is lit from its
        own direction with irradiance ∝ cos ψ(P)/|S − P|² (inverse-square
        law); the result is the irradiance-weighted mean BRDF over the disc.
      required: [type, distance, sample_radius]
      additionalProperties: false
      properties:
        type:
          type: string
          enum: [point]
          description: Discriminator.
        distance:
          type: number
          description: Distance d of the source from the sample centre (any length unit), 0 < d ≤ 10¹².
          exclusiveMinimum: 0
          maximum: 1.0e+12
          examples: [500]
        sample_radius:
          type: number
          description: Radius R of the disc sample, in the unit of `distance`; 0 ≤ R < distance (R = 0 is collimated light from ψ_c).
          minimum: 0
          examples: [20]

    Model:
      type: [string, 'null']
      description: |
        `physical` (default): the energy-consistent variant (normalised
        Beckmann distribution, the 1/4 Jacobian, varnish-internal cosines and
        the n² radiance law). `paper`: the paper's equations as published,
        rescaled to sr⁻¹ (divided by 4π). For bare, isotropic metal both
        agree to rounding.
      enum: [physical, paper, null]
      default: physical
    Tolerance:
      type: [number, 'null']
      description: Relative tolerance to which integrals over extended and point sources are converged (ignored for collimated light).
      default: 0.0001
      minimum: 1.0e-10
      maximum: 0.1
    Precision:
      type: [string, 'null']
      description: |
        `exact` (default): the f64 reference path. `fast`: f32 lanes with F
        as a per-wavelength Chebyshev series, **within 2e-5 relative of
        `exact`** — values below 1e-6 of the request's largest are within
        2e-5 of that largest instead. The bound is certified per value:
        values whose own error bound is too loose are recomputed exactly
        (`plan.fast.recomputed_geometries`), wavelengths whose F admits no
        series within its bound are evaluated exactly
        (`plan.fast.exact_wavelengths`). The fast path covers collimated
        light (any varnish; under a dispersive one the geometries are
        refracted per wavelength) and at
        least 4096 geometries (512 when every wavelength's fit of F is
        cached from an earlier request); other requests run exactly and say why in
        `plan.precision_note`. Either way a `fast` answer carries f32
        numbers (the shortest decimal form of each f32 in JSON, `<f4` in
        `.npy`), unless its largest value is below 1.2e-32, where f32 could
        not hold the promise: then f64 (`plan.value_type`).
      enum: [exact, fast, null]
      default: exact

    # ------------------------------------------------------------ geometry
    Range:
      type: object
      description: |
        A grid start, start + step, … up to and including stop (stop is
        included when it lies within 10⁻⁹·step of a grid point; each point is
        computed as start + i·step, without accumulated rounding).
        start = stop gives one point. Requires start ≤ stop and step > 0.
      required: [start, stop, step]
      additionalProperties: false
      properties:
        start:
          type: number
          description: First point.
        stop:
          type: number
          description: Last point (inclusive), ≥ start.
        step:
          type: number
          description: Spacing, > 0.
          exclusiveMinimum: 0
    IncidenceDeg:
      type: number
      description: Incidence ψ, degrees from the normal, in [0, 90]; the light is at L = (−sin ψ, 0, cos ψ).
      minimum: 0
      maximum: 90
    ObservationDeg:
      type: number
      description: Observation θ, degrees from the normal, in [0, 90].
      minimum: 0
      maximum: 90
    AzimuthDeg:
      type: number
      description: Azimuth φ of the observer, degrees, in [−180, 180]; 0 is the forward (specular) half-plane, 180 the back-scatter side.
      minimum: -180
      maximum: 180
    GeometryPoint:
      type: object
      description: One illumination/observation geometry.
      required: [incidence_deg, observation_deg]
      additionalProperties: false
      properties:
        incidence_deg:
          $ref: '#/components/schemas/IncidenceDeg'
        observation_deg:
          $ref: '#/components/schemas/ObservationDeg'
        azimuth_deg:
          anyOf:
            - $ref: '#/components/schemas/AzimuthDeg'
            - type: 'null'
          default: 0
    GeometryScan:
      type: object
      description: |
        A scan: each angle is a number or a Range; the geometries are their
        Cartesian product in the order incidence outermost, observation,
        azimuth innermost. Its size is checked before it is expanded (at most
        1 000 000 geometries, else 413).
      required: [incidence_deg, observation_deg]
      additionalProperties: false
      properties:
        incidence_deg:
          description: Incidence ψ in [0, 90] degrees, a number or a Range whose start and stop lie in [0, 90].
          oneOf:
            - $ref: '#/components/schemas/IncidenceDeg'
            - allOf:
                - $ref: '#/components/schemas/Range'
                - properties:
                    start: {minimum: 0, maximum: 90}
                    stop: {minimum: 0, maximum: 90}
        observation_deg:
          description: Observation θ in [0, 90] degrees, a number or a Range whose start and stop lie in [0, 90].
          oneOf:
            - $ref: '#/components/schemas/ObservationDeg'
            - allOf:
                - $ref: '#/components/schemas/Range'
                - properties:
                    start: {minimum: 0, maximum: 90}
                    stop: {minimum: 0, maximum: 90}
        azimuth_deg:
          description: Azimuth φ in [−180, 180] degrees, a number or a Range whose start and stop lie in [−180, 180].
          default: 0
          oneOf:
            - $ref: '#/components/schemas/AzimuthDeg'
            - allOf:
                - $ref: '#/components/schemas/Range'
                - properties:
                    start: {minimum: -180, maximum: 180}
                    stop: {minimum: -180, maximum: 180}
            - type: 'null'
    Geometry:
      description: |
        Where the BRDF is evaluated: a non-empty list of points (at most
        1 000 000; more is 413 `request_too_large`), or one scan. The results
        keep this order.
      oneOf:
        - type: array
          title: Points
          minItems: 1
          maxItems: 1000000
          items:
            $ref: '#/components/schemas/GeometryPoint'
        - $ref: '#/components/schemas/GeometryScan'

    # --------------------------------------------------------- wavelengths
    Wavelength:
      type: number
      description: Vacuum wavelength, nm, in [1, 10⁶]; must also lie within the metal's table.
      minimum: 1
      maximum: 1000000
    Wavelengths:
      description: |
        Vacuum wavelengths in nm: a non-empty list (kept in the given order)
        or a Range whose start and stop lie in [1, 10⁶]. At most 4 001
        wavelengths (more is 413 `request_too_large`). Every wavelength must
        lie within the range of the material's table (422
        `wavelength_out_of_range` otherwise); a constant index has no such
        limit.
      oneOf:
        - type: array
          title: List
          minItems: 1
          maxItems: 4001
          items:
            $ref: '#/components/schemas/Wavelength'
          examples: [[650]]
        - allOf:
            - $ref: '#/components/schemas/Range'
            - properties:
                start: {minimum: 1, maximum: 1000000}
                stop: {minimum: 1, maximum: 1000000}
          title: Range
          examples:
            - {start: 380, stop: 780, step: 10}

    # ----------------------------------------------------------- /v1/brdf
    BrdfRequest:
      type: object
      description: |
        The scene (`material`, `roughness`, `varnish`, `print`, `light`, `model`,
        `tolerance`, `precision`) plus `geometry` and `wavelengths_nm`.
        Members other than these are refused (422); `null` members count as
        absent.
      required: [material, roughness, geometry, wavelengths_nm]
      additionalProperties: false
      properties:
        material:
          $ref: '#/components/schemas/Material'
        roughness:
          $ref: '#/components/schemas/Roughness'
        varnish:
          $ref: '#/components/schemas/Varnish'
        print:
          $ref: '#/components/schemas/Print'
        light:
          $ref: '#/components/schemas/Light'
        model:
          $ref: '#/components/schemas/Model'
        tolerance:
          $ref: '#/components/schemas/Tolerance'
        precision:
          $ref: '#/components/schemas/Precision'
        geometry:
          $ref: '#/components/schemas/Geometry'
        wavelengths_nm:
          $ref: '#/components/schemas/Wavelengths'
    BrdfResponse:
      type: object
      required: [wavelengths_nm, units, results, plan]
      properties:
        wavelengths_nm:
          type: array
          description: The wavelengths evaluated, nm, in request order (a Range expanded); `brdf[j]` belongs to `wavelengths_nm[j]`.
          items:
            type: number
        units:
          type: string
          const: 1/sr
          description: Units of `brdf` (sr⁻¹).
        results:
          type: array
          description: One entry per geometry, in request order (a scan expanded incidence outermost, azimuth innermost).
          items:
            $ref: '#/components/schemas/BrdfResult'
        plan:
          $ref: '#/components/schemas/Plan'
    BrdfResult:
      type: object
      required: [incidence_deg, observation_deg, azimuth_deg, brdf]
      properties:
        incidence_deg:
          type: number
          description: Incidence ψ (of the central ray for extended and point sources), degrees.
        observation_deg:
          type: number
          description: Observation θ, degrees.
        azimuth_deg:
          type: number
          description: Azimuth φ, degrees (0 when the request omitted it).
        brdf:
          type: array
          description: BRDF in sr⁻¹, one per wavelength; finite and ≥ 0. Excludes the varnish's mirror reflection.
          items:
            type: number
            minimum: 0
        varnish_specular:
          type: array
          description: |
            Present only with a varnish: R_s, the weight of the varnish's own
            mirror reflection (a Dirac peak at θ = ψ, φ = 0, not part of
            `brdf`), one per wavelength — the unpolarised Fresnel reflectance
            of the air→varnish interface at the central incidence ψ_c and
            n_v(λ). Dimensionless, in [0, 1]; independent of the observation
            direction and of the light's spread.
          items:
            type: number
            minimum: 0
            maximum: 1
    Plan:
      type: object
      description: What was computed, what was skipped and why.
      required:
        - model
        - light
        - geometries
        - wavelengths
        - roughness
        - varnish
        - tolerance
        - collimated_geometries
        - skipped_integrals
        - integrated_geometries
        - quadrature_points
        - fresnel_shared_geometries
        - max_estimated_rel_error
        - converged
        - lobe_width_deg
        - evaluation
        - precision
        - compute_ms
      properties:
        model:
          type: string
          enum: [physical, paper]
          description: The model variant used.
        light:
          type: string
          enum: [collimated, extended, point]
          description: The kind of light source.
        geometries:
          type: integer
          minimum: 1
          description: Number of geometries evaluated.
        wavelengths:
          type: integer
          minimum: 1
          description: Number of wavelengths per geometry.
        roughness:
          type: string
          enum: [isotropic, anisotropic]
          description: '`isotropic` (the anisotropy terms are skipped) or `anisotropic`.'
        varnish:
          type: string
          enum: [none, constant, dispersive]
          description: |
            `none`: no varnish terms (no varnish, or a varnish of index
            exactly 1); `constant`: refraction computed once per geometry;
            `dispersive` (a Cauchy index with b ≠ 0): refraction, D and G per
            wavelength.
        tolerance:
          type: number
          description: The relative tolerance of the integrals (the request's, or the default 1e-4).
        collimated_geometries:
          type: integer
          minimum: 0
          description: Geometries evaluated as collimated light (all of them for a collimated source).
        skipped_integrals:
          type: integer
          minimum: 0
          description: Geometries of an extended or point source whose integral was skipped because the source's spread was negligible (see `skip_rule`); they are evaluated at the central ray.
        integrated_geometries:
          type: integer
          minimum: 0
          description: Geometries integrated over the source by adaptive Gauss–Kronrod (K15) quadrature.
        quadrature_points:
          type: integer
          minimum: 0
          description: Integrand evaluations in total (each one lobe plus the Fresnel term at every wavelength), including the probes that justified skips; 1 per collimated geometry.
        fresnel_shared_geometries:
          type: integer
          minimum: 0
          description: Collimated geometries (at more than 4 wavelengths, under no or a constant varnish) whose Fresnel factors were those of an earlier geometry of their block of 4096 with the same facet incidence ψ′, to the bit, and were reused instead of recomputed — F is the only factor that depends on wavelength, and scans repeat ψ′ (in the plane of incidence along every ψ + θ). The values are the same to the bit as without the reuse. A block stops looking for repeats when its first 256 geometries repeat fewer than a quarter.
        max_estimated_rel_error:
          type: number
          minimum: 0
          description: The largest estimated relative error of any integral (0 when nothing was integrated).
        converged:
          type: boolean
          description: False if any integral hit the quadrature budget before reaching the tolerance.
        lobe_width_deg:
          type: number
          description: Width 2·m_min of the narrowest lobe, degrees, against which the source's spread is judged.
        skip_rule:
          type: string
          description: The rule that decides when an integral is skipped, in words. Present for extended and point sources, absent for collimated light.
        evaluation:
          type: string
          enum: [batch, per_geometry]
          description: How the geometries were evaluated. `batch` — blocks of 512 geometries vectorised together (collimated light at 4 or fewer wavelengths, or at any number under a dispersive varnish, whose lobes differ per wavelength; or any collimated request with `precision` `fast`); `per_geometry` — each geometry's spectrum (or integral) on its own, vectorised over wavelengths.
        precision:
          type: string
          enum: [exact, fast]
          description: The precision used; `exact` when `fast` was asked for but does not apply (see `precision_note`).
        precision_note:
          type: string
          description: Why `fast` was asked for and `exact` used. Absent otherwise.
        value_type:
          type: string
          enum: [float32, float64]
          description: For `precision` `fast` only (absent otherwise), the type the values are written in, as JSON numbers and in `.npy`. `float32`, unless the request's largest value is below 1.2e-32 (or above float32's range), where float32 could not hold the promise; then `float64`.
        fast:
          $ref: '#/components/schemas/FastPlan'
        layers:
          type: object
          description: Present when the varnish has absorbing layers.
          required: [count, optical_depth_range]
          properties:
            count:
              type: integer
              minimum: 1
            optical_depth_range:
              type: array
              description: The smallest and largest summed optical depth τ over the wavelengths evaluated.
              minItems: 2
              maxItems: 2
              items:
                type: number
                minimum: 0
        print:
          type: object
          description: Present when the scene has a print.
          required: [overprints]
          properties:
            overprints:
              type: array
              description: Every overprint of non-zero Demichel area, in the order of its ink set (bit i for ink i); the areas sum to 1.
              items:
                type: object
                required: [inks, area]
                properties:
                  inks:
                    type: array
                    description: The inks printed there, in printing order (empty for the unprinted metal).
                    items:
                      type: string
                  area:
                    type: number
                    exclusiveMinimum: 0
                    maximum: 1
        compute_ms:
          type: number
          minimum: 0
          description: Time spent computing, milliseconds.
    FastPlan:
      type: object
      description: How `precision` `fast` went; present only when it ran.
      required: [rel_error_bound, negligible, recomputed_geometries, exact_wavelengths, fresnel_series_degree]
      properties:
        rel_error_bound:
          type: number
          description: The promise, 2e-5 relative to `exact`.
        negligible:
          type: number
          description: Values below this fraction (1e-6) of the request's largest are held to `rel_error_bound` of the largest instead.
        recomputed_geometries:
          type: integer
          minimum: 0
          description: Geometries whose f32 error bound was too loose (and whose values were not negligible), recomputed exactly.
        exact_wavelengths:
          type: integer
          minimum: 0
          description: Wavelengths whose F has no Chebyshev series within its bound (nearly lossless interfaces), evaluated exactly.
        fresnel_series_degree:
          type: integer
          minimum: 0
          description: The highest degree of the per-wavelength Chebyshev series of F.

    # ---------------------------------------------------------- /v1/color
    Illuminant:
      description: |
        The illuminant of the colour: a CIE standard illuminant by name
        (1 nm tables of CIE 15:2018, 380–780 nm) or a measured SPD. Default
        `D50`, the graphic-arts illuminant of ISO 13655.
      default: D50
      oneOf:
        - type: string
          title: Standard
          description: |
            `D50`, `D65`, `A` (tungsten, 2856 K), `E` (equal energy), `F2`
            (cool white fluorescent), `F7` (broadband daylight fluorescent),
            `F11` (narrow-band white fluorescent).
          enum: [D50, D65, A, E, F2, F7, F11]
        - $ref: '#/components/schemas/CustomIlluminant'
        - type: 'null'
          title: Absent
    CustomIlluminant:
      type: object
      title: Custom SPD
      description: |
        A relative spectral power distribution, interpolated linearly onto
        1 nm and never extrapolated: it must cover the colour range
        [start, stop] of `wavelengths_nm` (`integrate`) or all of 380–780 nm
        (`astm-e308`), and have some power where ȳ > 0 (422
        `invalid_parameter`, field `illuminant`, otherwise). Its scale is
        irrelevant (Y is normalised to 100). The response names it `custom`.
      required: [wavelengths_nm, values]
      additionalProperties: false
      properties:
        wavelengths_nm:
          type: array
          description: Strictly ascending wavelengths, nm, each finite and > 0; at least 2, as many as `values`.
          minItems: 2
          items:
            type: number
            exclusiveMinimum: 0
        values:
          type: array
          description: Relative power at each wavelength, ≥ 0.
          minItems: 2
          items:
            type: number
            minimum: 0
    Observer:
      type: [string, 'null']
      description: The CIE standard colorimetric observer, 1 nm tables 380–780 nm. `CIE1931_2` (default) is the 2° observer, `CIE1964_10` the 10° observer.
      enum: [CIE1931_2, CIE1964_10, null]
      default: CIE1931_2
    ColorMethod:
      type: [string, 'null']
      description: |
        `integrate` (default): β interpolated linearly onto 1 nm over
        [start, stop] and summed with the 1 nm tables; any ascending grid
        within 380–780 nm. `astm-e308`: the ASTM E308 (E2022) weighting
        factors of a 10 or 20 nm interval; the grid must be regular, of step
        10 or 20 nm, starting at 380 + k·step nm.
      enum: [integrate, astm-e308, null]
      default: integrate
    ColorWavelengths:
      description: |
        The colour grid, nm: where the BRDF is evaluated. A list (strictly
        ascending, at least 2) or a Range (start < stop), every wavelength
        within 380–780 nm, the range of the CIE 1 nm tables (422
        `invalid_parameter`, field `wavelengths_nm`, otherwise), and within
        the material's table (422 `wavelength_out_of_range` otherwise).
        Default 380–780 nm every 4 nm for D50, D65, A, E, F2 and F7, every
        2 nm for F11 and custom SPDs, every 10 nm with `astm-e308`: the
        cheapest step whose worst ΔE₀₀ against the 1 nm result stays below
        0.05 over every database metal (BENCHMARKS.md, colour grid sweep).
        `astm-e308` needs a regular 10 or 20 nm grid starting at 380 + k·step.
      oneOf:
        - allOf:
            - $ref: '#/components/schemas/Wavelengths'
            - minItems: 2
              items:
                minimum: 380
                maximum: 780
              properties:
                start: {minimum: 380, maximum: 780}
                stop: {minimum: 380, maximum: 780}
        - type: 'null'
          title: Absent
    ColorRequest:
      type: object
      description: |
        The scene (`material`, `roughness`, `varnish`, `light`, `model`,
        `tolerance`, `precision`, as for POST /v1/brdf) plus `geometry` and
        the colour settings. Members other than these are refused (422);
        `null` members count as absent. `tolerance` also sets which
        wavelengths are negligible (a tenth of it; see the plan).
      required: [material, roughness, geometry]
      additionalProperties: false
      properties:
        material:
          $ref: '#/components/schemas/Material'
        roughness:
          $ref: '#/components/schemas/Roughness'
        varnish:
          $ref: '#/components/schemas/Varnish'
        print:
          $ref: '#/components/schemas/Print'
        light:
          $ref: '#/components/schemas/Light'
        model:
          $ref: '#/components/schemas/Model'
        tolerance:
          $ref: '#/components/schemas/Tolerance'
        precision:
          $ref: '#/components/schemas/Precision'
        geometry:
          $ref: '#/components/schemas/Geometry'
        illuminant:
          $ref: '#/components/schemas/Illuminant'
        observer:
          $ref: '#/components/schemas/Observer'
        wavelengths_nm:
          $ref: '#/components/schemas/ColorWavelengths'
        method:
          $ref: '#/components/schemas/ColorMethod'
        include_spectrum:
          type: [boolean, 'null']
          description: Evaluate every wavelength of the grid (none is skipped) and return `radiance_factor` per result (and the SPECTRAL_NM_xxx columns in CGATS).
          default: false
    Xyz:
      type: array
      description: CIE X, Y, Z, on the scale where the perfect diffuser has Y = 100; Y > 100 near the mirror direction of glossy metal is valid.
      minItems: 3
      maxItems: 3
      items:
        type: number
    Lab:
      type: array
      description: CIE 1976 L*, a*, b*, relative to `white_xyz`; L* > 100 is valid where Y exceeds the white's.
      minItems: 3
      maxItems: 3
      items:
        type: number
    Lch:
      type: array
      description: L*, C*ab, h_ab (hue angle in degrees, in [0, 360); 0 for a neutral colour).
      minItems: 3
      maxItems: 3
      prefixItems:
        - type: number
        - type: number
          minimum: 0
        - type: number
          minimum: 0
          maximum: 360
    SrgbHex:
      type: string
      description: '`#rrggbb` of the encoded, clipped sRGB components (lowercase hex).'
      pattern: '^#[0-9a-f]{6}$'
      examples: ['#cfd0d1']
    ColorPlan:
      description: The Plan of POST /v1/brdf (for the wavelengths evaluated) plus the wavelengths skipped.
      allOf:
        - $ref: '#/components/schemas/Plan'
        - type: object
          required: [skipped_wavelengths_nm, skipped_wavelengths_reason]
          properties:
            wavelengths:
              type: integer
              minimum: 1
              description: Number of wavelengths evaluated per geometry (the grid minus `skipped_wavelengths_nm`).
            skipped_wavelengths_nm:
              type: array
              description: |
                Wavelengths of the grid that were not evaluated because their
                illuminant × observer weights are negligible: together they
                change each of X, Y, Z by at most a tenth of `tolerance`,
                relative to the white. Always empty with `include_spectrum`.
              items:
                type: number
            skipped_wavelengths_reason:
              type: string
              description: The skipping rule, in words.
    ColorViewing:
      type: object
      description: What the colours are taken under (common to /v1/color and /v1/multiangle).
      required: [illuminant, observer, method, white_xyz, wavelength_grid]
      properties:
        illuminant:
          type: string
          description: The illuminant's name, or `custom` for a measured SPD.
          enum: [D50, D65, A, E, F2, F7, F11, custom]
        observer:
          type: string
          enum: [CIE1931_2, CIE1964_10]
        method:
          type: string
          enum: [integrate, astm-e308]
        white_xyz:
          allOf:
            - $ref: '#/components/schemas/Xyz'
          description: XYZ of the perfect diffuser (β ≡ 1) under this illuminant, observer, method and grid; Y = 100. The reference white of CIELAB and the source white of the Bradford adaptation to D65.
        wavelength_grid:
          type: object
          description: The colour grid in brief (first and last wavelength, number of points), including any skipped wavelengths.
          required: [start_nm, stop_nm, count]
          properties:
            start_nm: {type: number}
            stop_nm: {type: number}
            count: {type: integer, minimum: 2}
        wavelengths_nm:
          type: array
          description: Only with `include_spectrum` (/v1/color). The colour grid, nm (a Range expanded); `radiance_factor[j]` belongs to `wavelengths_nm[j]`.
          items:
            type: number
    ColorResponse:
      allOf:
        - $ref: '#/components/schemas/ColorViewing'
        - type: object
          required: [results, plan]
          properties:
            results:
              type: array
              description: One entry per geometry, in request order (a scan expanded incidence outermost, azimuth innermost).
              items:
                $ref: '#/components/schemas/ColorResult'
            plan:
              $ref: '#/components/schemas/ColorPlan'
    ColorResult:
      type: object
      required: [incidence_deg, observation_deg, azimuth_deg, xyz, lab, lch, srgb, srgb_hex, srgb_linear, in_gamut]
      properties:
        incidence_deg:
          type: number
          description: Incidence ψ (of the central ray for extended and point sources), degrees.
        observation_deg:
          type: number
          description: Observation θ, degrees.
        azimuth_deg:
          type: number
          description: Azimuth φ, degrees (0 when the request omitted it).
        xyz:
          $ref: '#/components/schemas/Xyz'
        lab:
          $ref: '#/components/schemas/Lab'
        lch:
          $ref: '#/components/schemas/Lch'
        srgb:
          type: array
          description: sRGB (IEC 61966-2-1, Bradford-adapted to D65), encoded with the sRGB transfer function after clipping the linear components to [0, 1].
          minItems: 3
          maxItems: 3
          items:
            type: number
            minimum: 0
            maximum: 1
        srgb_hex:
          $ref: '#/components/schemas/SrgbHex'
        srgb_linear:
          type: array
          description: Linear sRGB components, unclipped (< 0 outside the gamut, > 1 for highlights brighter than the white).
          minItems: 3
          maxItems: 3
          items:
            type: number
        in_gamut:
          type: boolean
          description: True when every linear component lies in [0, 1] (to 10⁻⁹), i.e. `srgb` is not clipped.
        radiance_factor:
          type: array
          description: Only with `include_spectrum`. β(λ) = π·BRDF(λ) at each wavelength of `wavelengths_nm` (1 is the perfect diffuser; > 1 near the mirror direction). Excludes the varnish's mirror reflection.
          items:
            type: number
            minimum: 0

    # --------------------------------------------------------- /v1/render
    OptionalVector:
      description: A point or direction [x, y, z] in the world frame, or null (the default).
      oneOf:
        - $ref: '#/components/schemas/Vector'
        - type: 'null'
          title: Absent
    Vector:
      type: array
      description: A point or direction [x, y, z] in the world frame, each coordinate within ±1e9.
      minItems: 3
      maxItems: 3
      items:
        type: number
        minimum: -1000000000
        maximum: 1000000000
    FitRequest:
      type: object
      description: The starting scene, the free parameters, the measurements and the viewing they were measured under.
      required: [scene, free, measurements]
      additionalProperties: false
      properties:
        scene:
          $ref: '#/components/schemas/FitScene'
        free:
          type: array
          minItems: 1
          uniqueItems: true
          description: |
            The parameters to fit, each once: `m` (isotropic slope, 0.002–1);
            `m_parallel`, `m_perpendicular`, `stroke_azimuth_deg` (brushed;
            σ in [−90°, 90°], strokes being the same turned by 180°);
            `varnish_index` (a constant n_v, 1–2.5; adds a varnish of 1.5 to
            a scene without one); `layer_optical_depth` (one more absorbing
            layer in the varnish, τ(λ) = Σ c_k B_k(λ), c_k in [0, 5], on
            raised cosines B_k = cos²(π(λ − c)/200) centred at 400, 500, 600
            and 700 nm, flat beyond the first and last: a smooth, non-negative
            spectrum; reported as `layer_optical_depth_400nm` … and written
            into the scene as a table every 5 nm from 360 to 830 nm);
            `metal` (each candidate of `metals`, or every database metal whose
            table covers the wavelengths, is fitted; the best is kept);
            `nk_scale` (n and κ of the scene's material each times a factor in
            [0.5, 2], reported as `n_scale` and `k_scale`).
          items:
            type: string
            enum: [m, m_parallel, m_perpendicular, stroke_azimuth_deg, varnish_index, layer_optical_depth, metal, nk_scale]
        metals:
          type: [array, 'null']
          minItems: 1
          description: With `metal` free, the candidate database ids (GET /v1/metals); default every one.
          items:
            type: string
        measurements:
          description: The measurements, as a list or as a CGATS or CxF3 document (see the route).
          oneOf:
            - type: array
              minItems: 1
              maxItems: 500
              items:
                $ref: '#/components/schemas/FitMeasurement'
            - type: object
              title: CGATS
              required: [cgats]
              additionalProperties: false
              properties:
                cgats:
                  type: string
            - type: object
              title: CxF3
              required: [cxf]
              additionalProperties: false
              properties:
                cxf:
                  type: string
        illuminant:
          $ref: '#/components/schemas/Illuminant'
        observer:
          $ref: '#/components/schemas/Observer'
        method:
          $ref: '#/components/schemas/ColorMethod'
        wavelengths_nm:
          $ref: '#/components/schemas/ColorWavelengths'
        objective:
          type: [string, 'null']
          enum: [de2000, spectral_rms, null]
          description: '`de2000` (default when every measurement has `lab` or `xyz`) or `spectral_rms` (default when every one has a `spectrum`; evaluated at the spectra''s wavelengths, which must be the same for all, so `wavelengths_nm` must then be absent).'
        max_evaluations:
          type: [integer, 'null']
          minimum: 100
          maximum: 200000
          default: 20000
          description: Most evaluations of the scene (all starts and candidates together).
    FitScene:
      type: object
      description: A scene as for POST /v1/color (material, roughness, varnish, print, light, model, tolerance, precision), with the starting values of the free parameters.
      required: [material, roughness]
      additionalProperties: false
      properties:
        material:
          $ref: '#/components/schemas/Material'
        roughness:
          $ref: '#/components/schemas/Roughness'
        varnish:
          $ref: '#/components/schemas/Varnish'
        print:
          $ref: '#/components/schemas/Print'
        light:
          $ref: '#/components/schemas/Light'
        model:
          $ref: '#/components/schemas/Model'
        tolerance:
          $ref: '#/components/schemas/Tolerance'
        precision:
          $ref: '#/components/schemas/Precision'
    FitMeasurement:
      type: object
      description: One measurement, with exactly one of `lab` and `xyz`, and/or a `spectrum`.
      required: [aspecular_deg]
      additionalProperties: false
      properties:
        name:
          type: [string, 'null']
          maxLength: 128
        incidence_deg:
          type: [number, 'null']
          minimum: 0
          exclusiveMaximum: 90
          default: 45
        aspecular_deg:
          type: number
          minimum: -180
          maximum: 180
          description: γ, from the mirror direction towards the light; |incidence − γ| must be below 90°.
        azimuth_deg:
          type: [number, 'null']
          minimum: -360
          maximum: 360
          default: 0
          description: The azimuth of the instrument's plane of incidence on the sample, from the reference of `stroke_azimuth_deg`.
        lab:
          $ref: '#/components/schemas/Lab'
        xyz:
          $ref: '#/components/schemas/Xyz'
        spectrum:
          type: [object, 'null']
          required: [wavelengths_nm, values]
          additionalProperties: false
          properties:
            wavelengths_nm:
              type: array
              minItems: 2
              items:
                type: number
                exclusiveMinimum: 0
            values:
              type: array
              minItems: 2
              description: Radiance factors, 1.0 = the perfect diffuser (−0.1 to 1e4).
              items:
                type: number
        weight:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 1000000
          default: 1
    FitParameter:
      type: object
      required: [value]
      properties:
        value:
          description: The fitted value (the metal's id for `metal`).
          type: [number, string]
        uncertainty:
          type: [number, 'null']
          description: One standard uncertainty; null at a bound or where the data do not determine the parameter, with `uncertainty_note` saying which.
        uncertainty_note:
          type: string
        at_bound:
          type: boolean
        bounds:
          type: array
          items:
            type: number
        start:
          type: number
          description: The first start (the scene's value, within the bounds).
    FitResponse:
      type: object
      required: [scene, parameters, objective, illuminant, observer, residuals, predicted, converged, termination, iterations, evaluations, starts]
      properties:
        scene:
          type: object
          description: The request's scene with the fitted values written in.
        parameters:
          type: object
          additionalProperties:
            $ref: '#/components/schemas/FitParameter'
        objective:
          type: string
          enum: [de2000, spectral_rms]
        illuminant:
          type: string
        observer:
          type: string
        residuals:
          type: array
          items:
            type: object
            required: [name, incidence_deg, aspecular_deg, azimuth_deg, weight, predicted_lab]
            properties:
              name:
                type: string
              incidence_deg:
                type: number
              aspecular_deg:
                type: number
              azimuth_deg:
                type: number
              weight:
                type: number
              measured_lab:
                $ref: '#/components/schemas/Lab'
              predicted_lab:
                $ref: '#/components/schemas/Lab'
              de2000:
                type: number
                minimum: 0
              spectral_rms:
                type: number
                minimum: 0
        de2000:
          $ref: '#/components/schemas/FitSummary'
        spectral_rms:
          $ref: '#/components/schemas/FitSummary'
        predicted:
          type: object
          required: [incidence_deg, azimuth_deg, flop_index, results]
          properties:
            incidence_deg:
              type: number
            azimuth_deg:
              type: number
            flop_index:
              type: [number, 'null']
            flop_index_note:
              type: string
              description: Why `flop_index` is null.
            results:
              type: array
              minItems: 8
              maxItems: 8
              items:
                type: object
                required: [aspecular_deg, observation_deg, azimuth_deg, lab, lch, xyz, srgb_hex]
                properties:
                  aspecular_deg:
                    type: number
                  observation_deg:
                    type: number
                  azimuth_deg:
                    type: number
                  lab:
                    $ref: '#/components/schemas/Lab'
                  lch:
                    $ref: '#/components/schemas/Lch'
                  xyz:
                    $ref: '#/components/schemas/Xyz'
                  srgb_hex:
                    $ref: '#/components/schemas/SrgbHex'
        metals_tried:
          type: array
          description: With `metal` free, each candidate's RMS residual (or why it was skipped).
          items:
            type: object
        converged:
          type: boolean
        termination:
          type: string
        iterations:
          type: integer
        evaluations:
          type: integer
        starts:
          type: integer
        sum_of_squares:
          type: number
    FitSummary:
      type: object
      description: RMS, mean and largest residual over the measurements.
      required: [rms, mean, max]
      properties:
        rms:
          type: number
        mean:
          type: number
        max:
          type: number
    RenderRequest:
      type: object
      description: The scene (`material`, `roughness`, `varnish`, `print`, `model`, `tolerance`, `precision`; the scene's `light` must be absent or collimated — a render's lights are `lights`) plus the object, the camera, the lights and the output.
      required: [material, roughness, object, camera, lights]
      additionalProperties: false
      properties:
        material:
          $ref: '#/components/schemas/Material'
        roughness:
          $ref: '#/components/schemas/Roughness'
        varnish:
          $ref: '#/components/schemas/Varnish'
        print:
          $ref: '#/components/schemas/Print'
        light:
          $ref: '#/components/schemas/Light'
        model:
          $ref: '#/components/schemas/Model'
        tolerance:
          $ref: '#/components/schemas/Tolerance'
        precision:
          $ref: '#/components/schemas/Precision'
        object:
          $ref: '#/components/schemas/RenderObject'
        camera:
          $ref: '#/components/schemas/Camera'
        lights:
          type: array
          minItems: 1
          maxItems: 8
          items:
            $ref: '#/components/schemas/RenderLight'
        ambient:
          type: [object, 'null']
          description: |
            A uniform sky over the scene: radiance L_a in the lights'
            irradiance units per steradian (1/π lights a white Lambertian
            surface as a light of irradiance 1 facing it does), with its
            illuminant (D50 by default). Radiance 0 or an absent member: no
            sky.
          additionalProperties: false
          properties:
            radiance:
              type: [number, 'null']
              minimum: 0
              maximum: 1.0e9
            illuminant:
              $ref: '#/components/schemas/Illuminant'
        observer:
          $ref: '#/components/schemas/Observer'
        output:
          $ref: '#/components/schemas/RenderOutput'
        artwork:
          type: [object, 'null']
          description: |
            Coverage maps of the print's inks, by ink name: each a greyscale
            PNG (8 or 16 bits; alpha ignored), base64 (a `data:image/png;base64,`
            prefix is allowed), at most 4096 texels a side, mapped onto the
            object's surface coordinates — a plate across its width (along
            its tangent, left to right) and height (row 0 at the side of
            normal × tangent), a can around its circumference and along its
            height (row 0 at the top lid), a sphere by longitude and latitude
            — with the nearest texel. As on a separation, black is the ink's
            full coverage and white none: c = 1 − level/max. A mapped ink's
            `coverage` is replaced by its map; the others keep theirs. Each
            pixel mixes its overprints; (geometry, coverages) that repeat are
            evaluated once, and the plan counts the distinct
            `coverage_combinations`. An unknown ink, a string that is not
            base64 or a PNG that is not greyscale is a 422 on
            `artwork.<ink>`.
          additionalProperties:
            type: string
    RenderObject:
      description: The object, in world units (mm, say); `center` defaults to the origin.
      oneOf:
        - type: object
          title: Plate
          required: [type, width, height]
          additionalProperties: false
          properties:
            type: {type: string, enum: [plate]}
            width: {type: number, exclusiveMinimum: 0, maximum: 1000000000, description: 'Extent along the tangent.'}
            height: {type: number, exclusiveMinimum: 0, maximum: 1000000000, description: 'Extent along normal × tangent.'}
            center: {$ref: '#/components/schemas/OptionalVector'}
            normal: {allOf: [{$ref: '#/components/schemas/OptionalVector'}], description: 'The lit side; default [0, 0, 1].'}
            tangent: {allOf: [{$ref: '#/components/schemas/OptionalVector'}], description: 'The stroke azimuth''s 0°, made perpendicular to the normal (must not be parallel to it); default [1, 0, 0].'}
        - type: object
          title: Cylinder
          description: A closed can (side and two flat lids); 66 mm × 115 mm is a 330 ml can.
          required: [type, radius, height]
          additionalProperties: false
          properties:
            type: {type: string, enum: [cylinder]}
            radius: {type: number, exclusiveMinimum: 0, maximum: 1000000000}
            height: {type: number, exclusiveMinimum: 0, maximum: 1000000000}
            center: {$ref: '#/components/schemas/OptionalVector'}
            axis: {allOf: [{$ref: '#/components/schemas/OptionalVector'}], description: 'Default [0, 0, 1].'}
        - type: object
          title: Sphere
          required: [type, radius]
          additionalProperties: false
          properties:
            type: {type: string, enum: [sphere]}
            radius: {type: number, exclusiveMinimum: 0, maximum: 1000000000}
            center: {$ref: '#/components/schemas/OptionalVector'}
    Camera:
      type: object
      description: 'The camera: at `position`, looking at `look_at`, `up` the picture''s vertical (made perpendicular to the view; it must not be along it). Defaults: perspective, position [0, -300, 0], look_at the origin, up +z, fov 30°, 512 × 512, one sample per pixel.'
      additionalProperties: false
      properties:
        projection: {type: [string, 'null'], enum: [perspective, orthographic, null], default: perspective}
        position: {$ref: '#/components/schemas/OptionalVector'}
        look_at: {$ref: '#/components/schemas/OptionalVector'}
        up: {$ref: '#/components/schemas/OptionalVector'}
        fov_deg: {type: [number, 'null'], minimum: 0.01, maximum: 179, default: 30, description: 'Vertical field of view (perspective).'}
        ortho_height: {type: [number, 'null'], exclusiveMinimum: 0, maximum: 1000000000, default: 150, description: 'Height of the view in world units (orthographic).'}
        width: {type: [integer, 'null'], minimum: 1, maximum: 2048, default: 512}
        height: {type: [integer, 'null'], minimum: 1, maximum: 2048, default: 512, description: 'width × height at most 4 194 304.'}
        samples_per_pixel: {type: [integer, 'null'], minimum: 1, maximum: 64, default: 1, description: 'On a deterministic stratified grid: ⌈√s⌉ columns, the last row''s strata spread over its width.'}
    RenderLight:
      oneOf:
        - type: object
          title: Directional
          required: [type, direction]
          additionalProperties: false
          properties:
            type: {type: string, enum: [directional]}
            direction: {allOf: [{$ref: '#/components/schemas/Vector'}], description: 'Towards the light (not the zero vector).'}
            irradiance: {type: [number, 'null'], minimum: 0, maximum: 1000000000, default: 1, description: 'On a surface facing the light.'}
            angular_diameter_deg: {type: [number, 'null'], minimum: 0, maximum: 90, default: 0, description: '0: collimated; otherwise integrated as an extended source.'}
            illuminant: {$ref: '#/components/schemas/Illuminant'}
        - type: object
          title: Point
          required: [type, position, intensity]
          additionalProperties: false
          properties:
            type: {type: string, enum: [point]}
            position: {$ref: '#/components/schemas/Vector'}
            intensity: {type: number, minimum: 0, maximum: 1000000000000000, description: 'Irradiance I/d² at distance d, facing the light.'}
            illuminant: {$ref: '#/components/schemas/Illuminant'}
    RenderOutput:
      type: [object, 'null']
      additionalProperties: false
      properties:
        color_space: {type: [string, 'null'], enum: [srgb, display-p3, null], default: srgb}
        bit_depth: {type: [integer, 'null'], enum: [8, 16, null], default: 8}
        exposure: {type: [number, 'null'], minimum: -30, maximum: 30, default: 0, description: 'Stops: values are multiplied by 2^exposure before the tone map.'}
        tone_map: {type: [string, 'null'], enum: [clip, hue-preserving, null], default: clip}
    RenderPlan:
      type: object
      description: What a render did (the X-Glint-Plan header).
      properties:
        pixels: {type: integer}
        samples_per_pixel: {type: integer}
        hits: {type: integer, description: 'Samples that met the object.'}
        lit_samples: {type: integer, description: '(sample, light) pairs lit and seen: each needs the model at one geometry.'}
        evaluations: {type: integer, description: 'Distinct geometries evaluated.'}
        shared_geometries: {type: integer, description: 'lit_samples − evaluations: pairs that reused the evaluation of the same geometry.'}
        wavelengths: {type: integer}
        coverage_combinations: {type: integer, description: 'With an artwork: the distinct combinations of its coverages (each an overlay of its own).'}
        layers: {type: object, description: 'The absorbing layers, as in the Plan of /v1/brdf.'}
        print: {type: object, description: 'The print''s overprints at its inks'' own coverages, as in the Plan of /v1/brdf (an artwork replaces them pixel by pixel).'}
        lights: {type: integer}
        precision:
          type: string
          enum: [exact, fast]
          description: |
            `fast` when the scene asked for it and the fast path evaluated
            the collimated lights' geometries (directional lights without an
            angular size, point lights): each geometry's spectrum within
            `fast.rel_error_bound` of exact, relative, or of the largest
            value of its tile of 32 rows for values below `fast.negligible`
            of it; XYZ, a sum of the spectrum with non-negative weights,
            inherits the bound. Otherwise `exact`.
        precision_note: {type: string, description: 'Why `fast` was asked for and (some of) the render evaluated exactly: an artwork, lights with an angular size (integrated exactly), or fewer than 4096 samples (512 once the fits of F are cached).'}
        fast: {$ref: '#/components/schemas/FastPlan'}
        ambient:
          type: object
          description: |
            With a sky: its table of XYZ over the view angle (pieces of five
            nodes, a quartic through them, halved until it predicts the
            values midway between its nodes) and, for brushed metal, the
            strokes' azimuth (Chebyshev–Lobatto points in cos 2Δ, doubled
            until the interpolant predicts the added points), each node a
            hemisphere integral to an eighth of the tolerance, the
            interpolation to half of it.
          properties:
            radiance: {type: number}
            tables: {type: integer, description: '1, or with an artwork one per overprint of its mapped inks (2^k for k maps); the counts below are their sums, the nodes their largest.'}
            view_nodes: {type: integer}
            stroke_nodes: {type: integer, description: '1 for isotropic roughness.'}
            integrals: {type: integer, description: 'Hemisphere integrals computed, the table''s and the probes''.'}
            evaluations: {type: integer, description: 'BRDF evaluations they took.'}
            converged: {type: boolean, description: 'Whether every integral met its tolerance and every piece its test.'}
            tolerance: {type: number, description: 'Relative to the table''s largest value.'}
        compute_ms: {type: number}
    # ----------------------------------------------------- /v1/multiangle
    MultiangleRequest:
      type: object
      description: |
        The scene (as for POST /v1/brdf) plus the colour settings of POST
        /v1/color. No `geometry` (the six geometries are fixed) and no
        `include_spectrum`: either is refused (422). `null` members count as
        absent.
      required: [material, roughness]
      additionalProperties: false
      properties:
        material:
          $ref: '#/components/schemas/Material'
        roughness:
          $ref: '#/components/schemas/Roughness'
        varnish:
          $ref: '#/components/schemas/Varnish'
        print:
          $ref: '#/components/schemas/Print'
        light:
          $ref: '#/components/schemas/Light'
        model:
          $ref: '#/components/schemas/Model'
        tolerance:
          $ref: '#/components/schemas/Tolerance'
        precision:
          $ref: '#/components/schemas/Precision'
        illuminant:
          $ref: '#/components/schemas/Illuminant'
        observer:
          $ref: '#/components/schemas/Observer'
        wavelengths_nm:
          $ref: '#/components/schemas/ColorWavelengths'
        method:
          $ref: '#/components/schemas/ColorMethod'
    MultiangleResponse:
      allOf:
        - $ref: '#/components/schemas/ColorViewing'
        - type: object
          required: [incidence_deg, flop_index, results, plan]
          properties:
            incidence_deg:
              type: number
              const: 45
              description: The incidence of every geometry, degrees.
            flop_index:
              type: [number, 'null']
              minimum: 0
              description: FI = 2.69 (L*₁₅ − L*₁₁₀)^1.11 / (L*₄₅)^0.86; `null` when undefined (L*₁₅ < L*₁₁₀, or L*₄₅ ≤ 0).
            flop_index_note:
              type: string
              description: Present only when `flop_index` is null; says why it is undefined.
            results:
              type: array
              description: The six aspecular angles, in the order −15, 15, 25, 45, 75, 110.
              minItems: 6
              maxItems: 6
              items:
                $ref: '#/components/schemas/MultiangleResult'
            plan:
              $ref: '#/components/schemas/ColorPlan'
    MultiangleResult:
      type: object
      required: [aspecular_deg, observation_deg, azimuth_deg, lab, lch, xyz, srgb_hex]
      properties:
        aspecular_deg:
          type: number
          enum: [-15, 15, 25, 45, 75, 110]
          description: Aspecular angle γ, degrees from the mirror direction towards the light.
        observation_deg:
          type: number
          description: θ = |45 − γ|, degrees.
        azimuth_deg:
          type: number
          enum: [0, 180]
          description: φ = 0 when 45 − γ ≥ 0 (forward side), else 180 (the light's side).
        lab:
          $ref: '#/components/schemas/Lab'
        lch:
          $ref: '#/components/schemas/Lch'
        xyz:
          $ref: '#/components/schemas/Xyz'
        srgb_hex:
          $ref: '#/components/schemas/SrgbHex'

    # ----------------------------------------------------- /v1/difference
    LabTriple:
      type: array
      description: '[L*, a*, b*], each in [−1000, 1000].'
      minItems: 3
      maxItems: 3
      items:
        type: number
        minimum: -1000
        maximum: 1000
    DifferenceRequest:
      type: object
      required: [pairs]
      additionalProperties: false
      properties:
        pairs:
          type: array
          description: The pairs to compare, 1 to 100 000.
          minItems: 1
          maxItems: 100000
          items:
            type: object
            required: [lab1, lab2]
            additionalProperties: false
            properties:
              lab1:
                $ref: '#/components/schemas/LabTriple'
              lab2:
                $ref: '#/components/schemas/LabTriple'
    DifferenceResponse:
      type: object
      required: [results]
      properties:
        results:
          type: array
          description: One entry per pair, in request order.
          items:
            type: object
            required: [de2000, de76]
            properties:
              de2000:
                type: number
                minimum: 0
                description: CIEDE2000 ΔE₀₀ with k_L = k_C = k_H = 1 (symmetric in the two colours).
              de76:
                type: number
                minimum: 0
                description: CIE 1976 ΔE*ab, the Euclidean distance in L*a*b*.
