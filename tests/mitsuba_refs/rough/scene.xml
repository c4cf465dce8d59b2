<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="8"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="45"/>
    <transform name="to_world"><lookat origin="0, 2.2, 4.2" target="0, 0.35, 0" up="0, 1, 0"/></transform>
    <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/><rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
    <bsdf type="roughplastic">
      <string name="distribution" value="ggx"/>
      <float name="alpha" value="0.2"/>
      <rgb name="diffuse_reflectance" value="0.55, 0.45, 0.35"/>
    </bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="3"/><translate y="1.5" z="-1.5"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.6"/></bsdf>
  </shape>
  <shape type="cube">
    <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="30"/><translate x="-1.2" y="0.31"/></transform>
    <bsdf type="roughconductor">
      <string name="material" value="Au"/>
      <string name="distribution" value="ggx"/>
      <float name="alpha" value="0.15"/>
    </bsdf>
  </shape>
  <shape type="cube">
    <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="-20"/><translate x="-0.4" y="0.31" z="0.4"/></transform>
    <bsdf type="roughdielectric">
      <float name="alpha" value="0.1"/>
      <float name="int_ior" value="1.5"/>
    </bsdf>
  </shape>
  <shape type="cube">
    <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="15"/><translate x="0.4" y="0.31"/></transform>
    <bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.7, 0.2, 0.2"/></bsdf>
  </shape>
  <shape type="cube">
    <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="40"/><translate x="1.2" y="0.31" z="0.2"/></transform>
    <bsdf type="roughconductor">
      <string name="material" value="Al"/>
      <string name="distribution" value="ggx"/>
      <float name="alpha_u" value="0.05"/>
      <float name="alpha_v" value="0.35"/>
    </bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/><translate x="0.6" y="2.4" z="1.2"/></transform>
    <emitter type="area"><rgb name="radiance" value="40, 38, 34"/></emitter>
  </shape>
</scene>
