openapi: 3.1.0
info:
  title: Glint
  version: 0.1.0
  summary: Spectral BRDFs of varnished, brushed metals.
  description: |
    Glint computes the bidirectional reflectance distribution function (BRDF)
    of rough metal surfaces, bare or under a clear, plane varnish, lit by
    collimated, extended or point sources (MODEL.md is the specification of
    what is computed; API.md the HTTP contract this document agrees with).

    **Frame and units.** All angles are in degrees, all wavelengths are vacuum
    wavelengths in nanometres, and every BRDF is in sr⁻¹ (`"units": "1/sr"`).
    The mean surface normal is N = +z. The incidence ψ ∈ [0°, 90°] places the
    light at L = (−sin ψ, 0, cos ψ) (pointing towards the light, which lies on
    the −x side); the observation θ ∈ [0°, 90°] and the azimuth φ place the
    viewer at E = (sin θ cos φ, sin θ sin φ, cos θ). φ = 0 is the forward
    (specular) half-plane, so the mirror direction is θ = ψ, φ = 0; φ = 180°
    is the back-scatter side. Brushing strokes run along the azimuth σ
    (`stroke_azimuth_deg`), measured from +x towards +y.

    **Requests.** Bodies are JSON objects. Unknown members are refused (422
    `invalid_parameter`, naming the allowed ones); a member whose value is
    `null` is treated as absent, so its default applies. Every validation
    error names the field at fault (`error.field`, a JSON path such as
    `light.incidence_range_deg` or `geometry[3].observation_deg`) and says
    what is allowed.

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
  - name: metals
    description: The metal database (optical constants n(λ), κ(λ) with provenance).
  - name: brdf
    description: BRDF evaluation.

paths:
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
                type: string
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
        | work = Σ over geometries of the typical quadrature points × wavelengths | 2 × 10⁹ evaluations | 413 `request_too_large` |
        | quadrature budget per geometry | 2 000 Gauss–Kronrod (K15) panels for a 1-D integral; 120 panels per dimension for a 2-D integral | the integral stops, `plan.converged` is false |
        | computing time of one request | 60 s | 413 `request_too_large` (the computation is cancelled) |
        | waiting for a compute slot (all held by other requests) | 60 s | 503 `overloaded` |

        The typical number of quadrature points grows with the angular spread
        of the source relative to the width 2·m_min of the narrowest lobe:
        collimated light costs 1 evaluation per geometry; wide sources on
        very smooth surfaces cost the most. The `plan` of the response says
        what was computed, what was skipped and why.

        The body is read as JSON whatever its `Content-Type`. The response is
        always `application/json` (the NumPy `application/x-npy` form of
        API.md is not served yet). `precision: "fast"` is refused with 422
        for now.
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
      responses:
        '200':
          description: The BRDF values and the plan of the computation.
          content:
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
                  max_estimated_rel_error: 8.312280000419155e-17
                  converged: true
                  lobe_width_deg: 3.437746770784939
                  skip_rule: an integral is replaced by the central ray when the source's angular spread is below a quarter of the lobe width 2·m_min and the BRDF at the source's edges agrees with the central ray to half the tolerance at every wavelength
                  compute_ms: 0.26245
        '400':
          $ref: '#/components/responses/InvalidJson'
        '405':
          $ref: '#/components/responses/MethodNotAllowed'
        '413':
          $ref: '#/components/responses/RequestTooLarge'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/Internal'
        '503':
          $ref: '#/components/responses/Overloaded'

components:
  responses:
    InvalidJson:
      description: '`invalid_json`: the body is not valid JSON (the message gives the parser''s position).'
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
        values or 2 × 10⁹ evaluations (see POST /v1/brdf). Refused before any
        work; split the request.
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
    Overloaded:
      description: '`overloaded`: every compute slot was held by other requests for the whole 60 s time limit; retry later. (A computation that itself runs past the limit is refused as 413 `request_too_large`.)'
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

  schemas:
    # ------------------------------------------------------------------ errors
    Error:
      type: object
      description: |
        The body of every 4xx/5xx response. Codes and statuses:

        | code | status | meaning |
        |---|---|---|
        | `invalid_json` | 400 | the body is not valid JSON |
        | `invalid_parameter` | 422 | a field is missing, unknown, of the wrong type or out of range |
        | `unknown_metal` | 404 on GET /v1/metals/{id}; 422 inside a request body | no metal has this id |
        | `wavelength_out_of_range` | 422 | a requested wavelength lies outside the metal's table (the message names its range) |
        | `request_too_large` | 413 | body, geometries, wavelengths, values or work exceed the limits, or the computation ran past the time limit |
        | `not_found` | 404 | no such route |
        | `method_not_allowed` | 405 | the route does not accept this method |
        | `overloaded` | 503 | no compute slot was free within the time limit |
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
                - invalid_parameter
                - unknown_metal
                - wavelength_out_of_range
                - request_too_large
                - not_found
                - method_not_allowed
                - overloaded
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
    NkTableMaterial:
      type: object
      title: Custom table
      description: A table sent with the request, used like a database table (linear interpolation, no extrapolation).
      required: [nk]
      additionalProperties: false
      properties:
        nk:
          $ref: '#/components/schemas/NkTable'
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
        anisotropic for brushed metal (Eq. 19; MODEL.md §Ingredients).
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
          type: number
          description: Azimuth σ of the strokes, degrees, measured from +x towards +y (0 = strokes in the plane of incidence).
          default: 0
          minimum: -360
          maximum: 360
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
          type: array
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
          type: string
          description: |
            Weight w(ψ) of the rays: `uniform` w = 1 (the paper's "even
            simpler approximation") or `cauchy` w = cos²ψ = 1/(1 + tan²ψ)
            (Eq. 29).
          enum: [uniform, cauchy]
          default: uniform
        method:
          type: string
          description: |
            `shift` (Eq. 31, the paper's approximation): the central lobe
            shifted, B = BRDF at ψ_c observed at (θ + ψ_c − ψ, φ − Φ), folded
            through the normal when the shifted θ leaves [0°, 90°] and 0 past
            90°. `exact`: the full BRDF with the true incident direction
            L = (−sin ψ cos Φ, −sin ψ sin Φ, cos ψ), observed at (θ, φ).
          enum: [shift, exact]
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
      type: string
      description: |
        `physical` (default): the energy-consistent variant (normalised
        Beckmann distribution, the 1/4 Jacobian, varnish-internal cosines and
        the n² radiance law). `paper`: the paper's equations as published,
        rescaled to sr⁻¹ (divided by 4π). For bare, isotropic metal both
        agree to rounding.
      enum: [physical, paper]
      default: physical
    Tolerance:
      type: number
      description: Relative tolerance to which integrals over extended and point sources are converged (ignored for collimated light).
      default: 0.0001
      minimum: 1.0e-10
      maximum: 0.1
    Precision:
      type: string
      description: |
        `exact` (default): the f64 reference path. `fast` is reserved for a
        vectorised path and is currently refused with 422
        `invalid_parameter` (field `precision`).
      enum: [exact, fast]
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
          allOf:
            - $ref: '#/components/schemas/AzimuthDeg'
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
        The scene (`material`, `roughness`, `varnish`, `light`, `model`,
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
        - max_estimated_rel_error
        - converged
        - lobe_width_deg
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
        compute_ms:
          type: number
          minimum: 0
          description: Time spent computing, milliseconds.
