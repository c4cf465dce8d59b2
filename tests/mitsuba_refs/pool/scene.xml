<?xml version="1.0" encoding="utf-8"?>
<!-- Written by pathcuts export. -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="8"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0.0, 4.8, 2.6" target="0.0, 3.920708033463226, 2.1237168514592475" up="0.0, 0.4762831485407526, -0.879291966536774"/>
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
    <bsdf type="twosided" id="tiles">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.75, 0.8"/>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="walls">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.8, 0.75"/>
        </bsdf>
    </bsdf>
    <bsdf type="dielectric" id="water">
        <float name="int_ior" value="1.333"/>
        <float name="ext_ior" value="1"/>
    </bsdf>
    <shape type="sphere"><point name="center" value="0.6, 5.0, -0.8"/><float name="radius" value="0.5"/><emitter type="area"><rgb name="radiance" value="76.39437268410977"/></emitter></shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/floor.ply"/>
        <ref id="tiles"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/walls.ply"/>
        <ref id="walls"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/water.ply"/>
        <ref id="water"/>
    </shape>
</scene>
