<?xml version="1.0" encoding="utf-8"?>
<!-- Written by pathcuts export. -->
<scene version="3.0.0">
    <integrator type="ptracer">
        <integer name="max_depth" value="8"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="-0.2481790994870778, 3.2476284061966645, 4.296199194741587" target="-0.09838522085907514, 2.7093976482622297, 3.4668202432731388" up="0.09566197265336047, 0.8427975149544067, -0.5296613406458356"/>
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
    <bsdf type="twosided" id="floor">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.8, 0.8"/>
        </bsdf>
    </bsdf>
    <bsdf type="dielectric" id="glass">
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1"/>
    </bsdf>
    <emitter type="point">
        <point name="position" value="-2.2053782556390256, 4.063247522392557, 1.3204320419752131"/>
        <rgb name="intensity" value="60.0, 60.0, 60.0"/>
    </emitter>
    <shape type="ply">
        <string name="filename" value="scene-meshes/floor.ply"/>
        <ref id="floor"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="scene-meshes/slab.ply"/>
        <ref id="glass"/>
    </shape>
</scene>
