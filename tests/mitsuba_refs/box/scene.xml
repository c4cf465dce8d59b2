<?xml version="1.0" encoding="utf-8"?>
<!-- Written by pathcuts export. -->
<scene version="3.0.0">
    <integrator type="ptracer">
        <integer name="max_depth" value="8"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="70"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0.0, 0.2, 0.95" target="0.0, -0.158979079308869, 0.016654393796940448" up="0.0, 0.9333456062030595, -0.358979079308869"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="1"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="64"/>
            <string name="pixel_format" value="rgb"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <bsdf type="dielectric" id="glass">
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1"/>
    </bsdf>
    <bsdf type="twosided" id="gold">
        <bsdf type="conductor">
            <rgb name="eta" value="0.143119, 0.374957, 1.44248"/>
            <rgb name="k" value="3.98316, 2.38572, 1.60322"/>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="green">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.14, 0.55, 0.16"/>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="red">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.65, 0.12, 0.1"/>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="tiles">
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="scene-meshes/tiles.png"/>
                <string name="filter_type" value="bilinear"/>
                <string name="wrap_mode" value="repeat"/>
                <boolean name="raw" value="false"/>
                <transform name="to_uv"><matrix value="3.0 0.0 0 0.0 0.0 3.0 0 0.0 0 0 1 0 0 0 0 1"/></transform>
            </texture>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="white">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.75, 0.75, 0.72"/>
        </bsdf>
    </bsdf>
    <emitter type="point">
        <point name="position" value="0.15, 0.8, 0.1"/>
        <rgb name="intensity" value="3.0, 3.0, 3.0"/>
    </emitter>
    <shape type="ply">
        <string name="filename" value="scene-meshes/floor.ply"/>
        <ref id="tiles"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/white.ply"/>
        <ref id="white"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/red.ply"/>
        <ref id="red"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/green.ply"/>
        <ref id="green"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/glass.ply"/>
        <ref id="glass"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/gold.ply"/>
        <ref id="gold"/>
    </shape>
</scene>
